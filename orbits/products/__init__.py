"""What the pipeline produces for a user: convergence studies (:mod:`.studies`) and the
generated files of ``data/`` (:mod:`.data`, :mod:`.data_spatial`)."""
