"""DOP853 stepper, generic in the vector field (scipy's step sequence).

The explicit Runge-Kutta pair of Dormand and Prince of order 8 with the 5th/3rd-order combined
error estimate (Hairer, Norsett & Wanner, *Solving ODEs I*, Sec. II.10), with the step
controller, initial-step selection and 7th-order dense output of
``scipy.integrate.solve_ivp(method="DOP853")``: same coefficients, SAFETY = 0.9, step factors in
[0.2, 10], error exponent -1/8, RMS error norm scaled by ``atol + rtol * max(|y_old|, |y_new|)``
over all components (STM included).  The field is :func:`orbits.core.fields.field` with its
arguments ``field_args`` (the generated kernel's address and data); ``npos`` (2 or 3) is the
number of position components, used only by the ``min_radius`` guard.
"""

import math

import numpy as np
from numba import njit

from .fields import INNER, distance2_min, field
from .status import COLLISION, INTERRUPTED, MAX_STEPS, NON_FINITE, STEP_UNDERFLOW, SUCCESS

# DOP853 coefficients (Hairer's DOP853 Fortran code; the same numbers as scipy's
# dop853_coefficients.py).  Stages 0-11 make the step, stage 12 is f(t + h, y_new), stages
# 13-15 are the extra evaluations of the dense output.
# ---------------------------------------------------------------------------------------------
_A = np.zeros((16, 16))
_A[1, 0] = 5.26001519587677318785587544488e-2
_A[2, :2] = [1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2]
_A[3, [0, 2]] = [2.95875854768068491816892993775e-2, 8.87627564304205475450678981324e-2]
_A[4, [0, 2, 3]] = [2.41365134159266685502369798665e-1, -8.84549479328286085344864962717e-1,
                    9.24834003261792003115737966543e-1]
_A[5, [0, 3, 4]] = [3.7037037037037037037037037037e-2, 1.70828608729473871279604482173e-1,
                    1.25467687566822425016691814123e-1]
_A[6, [0, 3, 4, 5]] = [3.7109375e-2, 1.70252211019544039314978060272e-1,
                       6.02165389804559606850219397283e-2, -1.7578125e-2]
_A[7, [0, 3, 4, 5, 6]] = [3.70920001185047927108779319836e-2, 1.70383925712239993810214054705e-1,
                          1.07262030446373284651809199168e-1, -1.53194377486244017527936158236e-2,
                          8.27378916381402288758473766002e-3]
_A[8, [0, 3, 4, 5, 6, 7]] = [6.24110958716075717114429577812e-1, -3.36089262944694129406857109825,
                             -8.68219346841726006818189891453e-1, 2.75920996994467083049415600797e1,
                             2.01540675504778934086186788979e1, -4.34898841810699588477366255144e1]
_A[9, [0, 3, 4, 5, 6, 7, 8]] = [
    4.77662536438264365890433908527e-1, -2.48811461997166764192642586468,
    -5.90290826836842996371446475743e-1, 2.12300514481811942347288949897e1,
    1.52792336328824235832596922938e1, -3.32882109689848629194453265587e1,
    -2.03312017085086261358222928593e-2]
_A[10, [0, 3, 4, 5, 6, 7, 8, 9]] = [
    -9.3714243008598732571704021658e-1, 5.18637242884406370830023853209,
    1.09143734899672957818500254654, -8.14978701074692612513997267357,
    -1.85200656599969598641566180701e1, 2.27394870993505042818970056734e1,
    2.49360555267965238987089396762, -3.0467644718982195003823669022]
_A[11, [0, 3, 4, 5, 6, 7, 8, 9, 10]] = [
    2.27331014751653820792359768449, -1.05344954667372501984066689879e1,
    -2.00087205822486249909675718444, -1.79589318631187989172765950534e1,
    2.79488845294199600508499808837e1, -2.85899827713502369474065508674,
    -8.87285693353062954433549289258, 1.23605671757943030647266201528e1,
    6.43392746015763530355970484046e-1]
_A[12, [0, 5, 6, 7, 8, 9, 10, 11]] = [
    5.42937341165687622380535766363e-2, 4.45031289275240888144113950566,
    1.89151789931450038304281599044, -5.8012039600105847814672114227,
    3.1116436695781989440891606237e-1, -1.52160949662516078556178806805e-1,
    2.01365400804030348374776537501e-1, 4.47106157277725905176885569043e-2]
_A[13, [0, 6, 7, 8, 9, 10, 11, 12]] = [
    5.61675022830479523392909219681e-2, 2.53500210216624811088794765333e-1,
    -2.46239037470802489917441475441e-1, -1.24191423263816360469010140626e-1,
    1.5329179827876569731206322685e-1, 8.20105229563468988491666602057e-3,
    7.56789766054569976138603589584e-3, -8.298e-3]
_A[14, [0, 5, 6, 7, 10, 11, 12, 13]] = [
    3.18346481635021405060768473261e-2, 2.83009096723667755288322961402e-2,
    5.35419883074385676223797384372e-2, -5.49237485713909884646569340306e-2,
    -1.08347328697249322858509316994e-4, 3.82571090835658412954920192323e-4,
    -3.40465008687404560802977114492e-4, 1.41312443674632500278074618366e-1]
_A[15, [0, 5, 6, 7, 8, 12, 13, 14]] = [
    -4.28896301583791923408573538692e-1, -4.69762141536116384314449447206,
    7.68342119606259904184240953878, 4.06898981839711007970213554331,
    3.56727187455281109270669543021e-1, -1.39902416515901462129418009734e-3,
    2.9475147891527723389556272149, -9.15095847217987001081870187138]

# 8th-order weights (row 12 of A: the 13th stage is evaluated at y_new).
_B = _A[12, :12].copy()

# Error estimators over stages 0-12: E5 (5th order) and E3 (3rd order, B minus bhh).
_E3 = np.zeros(13)
_E3[:12] = _B
_E3[0] -= 0.244094488188976377952755905512
_E3[8] -= 0.733846688281611857341361741547
_E3[11] -= 0.220588235294117647058823529412e-1
_E5 = np.zeros(13)
_E5[[0, 5, 6, 7, 8, 9, 10, 11]] = [
    0.1312004499419488073250102996e-1, -0.1225156446376204440720569753e+1,
    -0.4957589496572501915214079952, 0.1664377182454986536961530415e+1,
    -0.3503288487499736816886487290, 0.3341791187130174790297318841,
    0.8192320648511571246570742613e-1, -0.2235530786388629525884427845e-1]

# Dense output: coefficients of the 4 highest interpolant terms over all 16 stages.
_D = np.zeros((4, 16))
_D[0, [0, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]] = [
    -0.84289382761090128651353491142e+1, 0.56671495351937776962531783590,
    -0.30689499459498916912797304727e+1, 0.23846676565120698287728149680e+1,
    0.21170345824450282767155149946e+1, -0.87139158377797299206789907490,
    0.22404374302607882758541771650e+1, 0.63157877876946881815570249290,
    -0.88990336451333310820698117400e-1, 0.18148505520854727256656404962e+2,
    -0.91946323924783554000451984436e+1, -0.44360363875948939664310572000e+1]
_D[1, [0, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]] = [
    0.10427508642579134603413151009e+2, 0.24228349177525818288430175319e+3,
    0.16520045171727028198505394887e+3, -0.37454675472269020279518312152e+3,
    -0.22113666853125306036270938578e+2, 0.77334326684722638389603898808e+1,
    -0.30674084731089398182061213626e+2, -0.93321305264302278729567221706e+1,
    0.15697238121770843886131091075e+2, -0.31139403219565177677282850411e+2,
    -0.93529243588444783865713862664e+1, 0.35816841486394083752465898540e+2]
_D[2, [0, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]] = [
    0.19985053242002433820987653617e+2, -0.38703730874935176555105901742e+3,
    -0.18917813819516756882830838328e+3, 0.52780815920542364900561016686e+3,
    -0.11573902539959630126141871134e+2, 0.68812326946963000169666922661e+1,
    -0.10006050966910838403183860980e+1, 0.77771377980534432092869265740,
    -0.27782057523535084065932004339e+1, -0.60196695231264120758267380846e+2,
    0.84320405506677161018159903784e+2, 0.11992291136182789328035130030e+2]
_D[3, [0, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]] = [
    -0.25693933462703749003312586129e+2, -0.15418974869023643374053993627e+3,
    -0.23152937917604549567536039109e+3, 0.35763911791061412378285349910e+3,
    0.93405324183624310003907691704e+2, -0.37458323136451633156875139351e+2,
    0.10409964950896230045147246184e+3, 0.29840293426660503123344363579e+2,
    -0.43533456590011143754432175058e+2, 0.96324553959188282948394950600e+2,
    -0.39177261675615439165231486172e+2, -0.14972683625798562581422125276e+3]

_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_ERROR_EXPONENT = -1.0 / 8.0  # -1 / (error estimator order 7 + 1)


@njit(**INNER)
def _rms_scaled(v, scale):
    acc = 0.0
    for i in range(v.shape[0]):
        q = v[i] / scale[i]
        acc += q * q
    return math.sqrt(acc / v.shape[0])


# The nonzero coefficients of each stage row, in column order (padded): the stage sums below
# add exactly the terms (and in the order) of the written-out sparse formula.
_NNZ = np.array([np.count_nonzero(_A[s, :s]) for s in range(16)], dtype=np.int64)
_IDX = np.zeros((16, 9), dtype=np.int64)
_COEF = np.zeros((16, 9))
for _s in range(16):
    _cols = np.flatnonzero(_A[_s, :_s])
    _IDX[_s, :_cols.size] = _cols
    _COEF[_s, :_cols.size] = _A[_s, _cols]


# Stage ranges as int64 values, not literals: a literal argument makes numba compile one
# specialisation of _stages per call site.
_I1, _I12, _I13, _I16 = (np.int64(v) for v in (1, 12, 13, 16))


@njit(**INNER)
def _stages(K, y, h, field_args, work, first, last):
    """Stages ``first..last - 1``: ``K[s] = f(y + h sum_j A[s, j] K[j])`` over the nonzero
    ``A[s, j]`` (1..11 make the step, 13..15 the dense output)."""
    n = y.shape[0]
    for s in range(first, last):
        for i in range(n):
            acc = 0.0
            for m in range(_NNZ[s]):
                acc += _COEF[s, m] * K[_IDX[s, m], i]
            work[i] = y[i] + h * acc
        field(work, field_args, K[s])


# ---------------------------------------------------------------------------------------------
# The integrator kernel
# ---------------------------------------------------------------------------------------------
@njit(**INNER)
def dop853(field_args, npos, y0, t_end, mu, rtol, atol, times, max_steps, min_radius, y_out,
           samples, abort):
    """Integrate from t = 0 to ``t_end`` (either sign); see the module docstring.

    Writes the last state reached into ``y_out`` and the states at ``times`` (sorted in the
    direction of integration) into the rows of ``samples``.  A nonzero ``abort[0]``, read
    before every step (another thread sets it), ends the run with status INTERRUPTED.
    Returns ``(status, t, steps, rejected, evaluations, n_sampled)``.  Work arrays are
    allocated once, before the step loop.
    """
    n = y0.shape[0]
    # one allocation for all work arrays: 16 stages, 7 interpolant rows, y, y_new, work, scale
    buf = np.empty((27, n))
    K = buf[:16]
    F = buf[16:23]
    y = buf[23]
    y_new = buf[24]
    work = buf[25]
    scale = buf[26]
    for i in range(n):  # a loop, not y[:] = y0: the slice's shape check compiles a lot of
        y[i] = y0[i]    # error-message formatting
    n_times = times.shape[0]

    t = 0.0
    steps = 0
    rejected = 0
    nfev = 0
    isample = 0
    status = SUCCESS
    direction = 1.0 if t_end >= 0.0 else -1.0
    length = abs(t_end)
    h_abs = 0.0
    h = 0.0

    if distance2_min(y, mu, npos) < min_radius * min_radius:
        status = COLLISION
    elif length > 0.0:
        # -- initial step (Hairer, Norsett & Wanner II.4; scipy's select_initial_step) --
        field(y, field_args, K[0])
        nfev += 1
        for i in range(n):
            scale[i] = atol + abs(y[i]) * rtol
        d0 = _rms_scaled(y, scale)
        d1 = _rms_scaled(K[0], scale)
        if d0 < 1e-5 or d1 < 1e-5:
            h0 = 1e-6
        else:
            h0 = 0.01 * d0 / d1
        h0 = min(h0, length)
        for i in range(n):
            work[i] = y[i] + h0 * direction * K[0, i]
        field(work, field_args, K[1])
        nfev += 1
        for i in range(n):
            work[i] = K[1, i] - K[0, i]
        d2 = _rms_scaled(work, scale) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        h_abs = min(100.0 * h0, h1, length)

    # -- step loop: K[0] holds f(t, y) on entry --
    while status == SUCCESS and direction * (t - t_end) < 0.0:
        if steps >= max_steps:
            status = MAX_STEPS
            break
        if abort[0] != 0:
            status = INTERRUPTED
            break
        min_step = 10.0 * abs(np.nextafter(t, direction * np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        step_rejected = False
        while True:
            if h_abs < min_step:
                status = STEP_UNDERFLOW
                break
            t_new = t + h_abs * direction
            if direction * (t_new - t_end) > 0.0:
                t_new = t_end
            h = t_new - t
            h_abs = abs(h)

            _stages(K, y, h, field_args, work, _I1, _I12)
            for i in range(n):  # _B = _A[12, :12]: the nonzero weights are stage 12's
                acc = _COEF[12, 0] * K[0, i]
                for m in range(1, _NNZ[12]):
                    acc += _COEF[12, m] * K[_IDX[12, m], i]
                y_new[i] = y[i] + h * acc
            field(y_new, field_args, K[12])
            nfev += 12

            # combined 5th/3rd-order error estimate, RMS norm
            e5 = 0.0
            e3 = 0.0
            for i in range(n):
                sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                a5 = _E5[0] * K[0, i]
                a3 = _E3[0] * K[0, i]
                for m in range(1, _NNZ[12]):  # columns 5..11, in order
                    j = _IDX[12, m]
                    a5 += _E5[j] * K[j, i]
                    a3 += _E3[j] * K[j, i]
                a5 /= sc
                a3 /= sc
                e5 += a5 * a5
                e3 += a3 * a3
            if e5 == 0.0 and e3 == 0.0:
                err = 0.0
            else:
                err = h_abs * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if not math.isfinite(err):
                status = NON_FINITE
                break

            if err < 1.0:
                if err == 0.0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * err ** _ERROR_EXPONENT)
                if step_rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            h_abs *= max(_MIN_FACTOR, _SAFETY * err ** _ERROR_EXPONENT)
            step_rejected = True
            rejected += 1
        if status != SUCCESS:
            break

        # -- dense output for the requested times in (t, t_new] (and t = 0 in the first step) --
        if isample < n_times and direction * (times[isample] - t_new) <= 0.0:
            _stages(K, y, h, field_args, work, _I13, _I16)
            nfev += 3
            for i in range(n):
                dy = y_new[i] - y[i]
                F[0, i] = dy
                F[1, i] = h * K[0, i] - dy
                F[2, i] = 2.0 * dy - h * (K[12, i] + K[0, i])
                for r in range(4):
                    acc = 0.0
                    for j in range(16):
                        acc += _D[r, j] * K[j, i]
                    F[3 + r, i] = h * acc
            while isample < n_times and direction * (times[isample] - t_new) <= 0.0:
                if times[isample] == t_new:  # the step end itself: exact, not interpolated
                    for i in range(n):
                        samples[isample, i] = y_new[i]
                    isample += 1
                    continue
                x = (times[isample] - t) / h
                for i in range(n):
                    # nested form: alternate factors x and (1 - x), highest term first
                    v = 0.0
                    for r in range(6, -1, -1):
                        v += F[r, i]
                        if r % 2 == 0:
                            v *= x
                        else:
                            v *= 1.0 - x
                    samples[isample, i] = v + y[i]
                isample += 1

        steps += 1
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            K[0, i] = K[12, i]  # FSAL: f(t_new, y_new) starts the next step
        if distance2_min(y, mu, npos) < min_radius * min_radius:
            status = COLLISION

    # duration 0: every requested time is t = 0
    if length == 0.0 and status == SUCCESS:
        while isample < n_times:
            for i in range(n):
                samples[isample, i] = y[i]
            isample += 1
    for i in range(n):
        y_out[i] = y[i]
    return status, t, steps, rejected, nfev, isample
