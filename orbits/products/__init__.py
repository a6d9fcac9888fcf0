"""What the pipeline produces for a user: convergence studies of the periodic series
(:mod:`.studies`) and of the tori (:mod:`.torus_studies`) and the
generated files of ``data/`` (:mod:`.data`, :mod:`.data_spatial`)."""
