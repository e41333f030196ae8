/* The model-independent core of a ctc-dynamics FMU (shared by the FMI 2 and FMI 3 glue):
 * the instance's values, the value-reference layout, directional derivatives from the
 * generated Jacobians, the embedded Dormand-Prince 5(4) integrator of Co-Simulation and the
 * FMU states (copies of the core) behind both standards' Get/Set/Serialize functions.
 * Written for ctc-fmu (docs/fmu.md); it reads the model through the macros of
 * ctc_fmu_model.h, which `ctc fmu` writes beside it. C99, no global state. */
#ifndef CTC_FMU_CORE_H
#define CTC_FMU_CORE_H

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "ctc_fmu_model.h"

/* C99 has no zero-length arrays: a model without inputs or outputs keeps one unused slot. */
#define CTC_NU_A (CTC_NU > 0 ? CTC_NU : 1)
#define CTC_NY_A (CTC_NY > 0 ? CTC_NY : 1)
/* Rows of the output Jacobians: the NY eliminated unknowns, then the NO named outputs. */
#define CTC_NYO_A (CTC_NY + CTC_NO > 0 ? CTC_NY + CTC_NO : 1)
#define CTC_NP_A (CTC_NP > 0 ? CTC_NP : 1)

/* Value references (docs/fmu.md): states, derivatives, inputs, outputs, parameters, time. */
#define CTC_VR_X 0u
#define CTC_VR_XD ((unsigned)CTC_N)
#define CTC_VR_U ((unsigned)(2 * CTC_N))
#define CTC_VR_Y ((unsigned)(2 * CTC_N + CTC_NU))
#define CTC_VR_P ((unsigned)(2 * CTC_N + CTC_NU + CTC_NY + CTC_NO))
#define CTC_VR_TIME ((unsigned)(2 * CTC_N + CTC_NU + CTC_NY + CTC_NO + CTC_NP))

/* The Co-Simulation integrator's defaults: those of `ctc simulate`. */
#ifndef CTC_RTOL
#define CTC_RTOL 1e-8
#endif
#ifndef CTC_ATOL
#define CTC_ATOL 1e-10
#endif
#ifndef CTC_MAX_STEPS
#define CTC_MAX_STEPS 100000L
#endif

/* The values of one instance. */
typedef struct {
    double time;
    double x[CTC_N];
    double u[CTC_NU_A];
    double pv[CTC_NP_A];
    ctc_params p;
    /* The derivatives at (time, x, u, p) when xd_valid. */
    double xd[CTC_N];
    int xd_valid;
    /* Co-Simulation: tolerances and the step size carried from one doStep to the next. */
    double rtol;
    double atol;
    double h;
    long steps;
} ctc_core;

/* The default values: states and inputs 0, parameters as written into the FMU. */
static void ctc_core_reset(ctc_core *c)
{
    ctc_params d = ctc_default_params();
    memset(c, 0, sizeof *c);
    ctc_params_to_array(&d, c->pv);
    ctc_params_from_array(c->pv, &c->p);
    c->rtol = CTC_RTOL;
    c->atol = CTC_ATOL;
}

/* The derivatives at the current values (cached until a value changes). */
static const double *ctc_core_derivatives(ctc_core *c)
{
    if (!c->xd_valid) {
        ctc_rhs(c->x, c->u, &c->p, c->xd);
        c->xd_valid = 1;
    }
    return c->xd;
}

/* Reads value reference `vr`; 0 on success, -1 if there is no such variable. */
static int ctc_core_get(ctc_core *c, unsigned vr, double *v)
{
    if (vr < CTC_VR_XD) {
        *v = c->x[vr - CTC_VR_X];
    } else if (vr < CTC_VR_U) {
        *v = ctc_core_derivatives(c)[vr - CTC_VR_XD];
    } else if (vr < CTC_VR_Y) {
        *v = c->u[vr - CTC_VR_U];
    } else if (vr < CTC_VR_Y + CTC_NY) {
        double y[CTC_NY_A];
        ctc_outputs(c->x, c->u, &c->p, y);
        *v = y[vr - CTC_VR_Y];
    } else if (vr < CTC_VR_P) {
        /* The named outputs after the unknowns; they may use der(): A x' = ... is solved. */
        double y[CTC_NYO_A];
        ctc_named_outputs(c->x, c->u, &c->p, y);
        *v = y[vr - CTC_VR_Y - CTC_NY];
    } else if (vr < CTC_VR_TIME) {
        *v = c->pv[vr - CTC_VR_P];
    } else if (vr == CTC_VR_TIME) {
        *v = c->time;
    } else {
        return -1;
    }
    return 0;
}

/* Sets value reference `vr`; 0 on success, -1 if there is no such variable, -2 if it cannot
 * be set (a derivative, an output, the time). */
static int ctc_core_set(ctc_core *c, unsigned vr, double v)
{
    if (vr < CTC_VR_XD) {
        c->x[vr - CTC_VR_X] = v;
    } else if (vr < CTC_VR_U) {
        return -2;
    } else if (vr < CTC_VR_Y) {
        c->u[vr - CTC_VR_U] = v;
    } else if (vr < CTC_VR_P) {
        return -2;
    } else if (vr < CTC_VR_TIME) {
        c->pv[vr - CTC_VR_P] = v;
        ctc_params_from_array(c->pv, &c->p);
    } else if (vr == CTC_VR_TIME) {
        return -2;
    } else {
        return -1;
    }
    c->xd_valid = 0;
    return 0;
}

/* The directional derivative of the unknowns (derivatives, states and the outputs: the
 * eliminated unknowns and the named outputs) along the seed `dv_known` of the knowns (states and inputs), exact from the
 * generated Jacobians `∂f/∂x`, `∂f/∂u` and the output Jacobians `dy/dx`, `dy/du` (the total
 * derivatives through `ẋ = f(x, u)`; rows NY unknowns, then NO named outputs). Returns 0, or the
 * position + 1 of the first reference that is not supported (an unknown that is not a
 * derivative, a state or an output, a known that is not a state or an input). */
static size_t ctc_core_directional(ctc_core *c, const unsigned *unknown, size_t n_unknown,
                                   const unsigned *known, size_t n_known,
                                   const double *dv_known, double *dv_unknown)
{
    double J[CTC_N * CTC_N];
    double Ju[CTC_N * CTC_NU_A];
    double Jy[CTC_NYO_A * CTC_N];
    double Jyu[CTC_NYO_A * CTC_NU_A];
    int outputs_done = 0;
    double dx[CTC_N];
    double du[CTC_NU_A];
    size_t i, j;
    int k;
    for (k = 0; k < CTC_N; ++k) {
        dx[k] = 0.0;
    }
    for (k = 0; k < CTC_NU_A; ++k) {
        du[k] = 0.0;
    }
    for (j = 0; j < n_known; ++j) {
        if (known[j] < CTC_VR_XD) {
            dx[known[j] - CTC_VR_X] += dv_known[j];
        } else if (known[j] >= CTC_VR_U && known[j] < CTC_VR_Y) {
            du[known[j] - CTC_VR_U] += dv_known[j];
        } else {
            return n_unknown + j + 1;
        }
    }
    ctc_jacobian(c->x, c->u, &c->p, J);
    if (CTC_NU > 0) {
        ctc_input_jacobian(c->x, c->u, &c->p, Ju);
    }
    for (i = 0; i < n_unknown; ++i) {
        unsigned vr = unknown[i];
        double s = 0.0;
        if (vr >= CTC_VR_XD && vr < CTC_VR_U) {
            unsigned r = vr - CTC_VR_XD;
            for (k = 0; k < CTC_N; ++k) {
                s += J[r * CTC_N + k] * dx[k];
            }
            for (k = 0; k < CTC_NU; ++k) {
                s += Ju[r * CTC_NU_A + k] * du[k];
            }
        } else if (vr < CTC_VR_XD) {
            s = dx[vr];
        } else if (vr >= CTC_VR_Y && vr < CTC_VR_P) {
            unsigned r = vr - CTC_VR_Y;
            if (!outputs_done) {
                ctc_output_jacobian(c->x, c->u, &c->p, Jy);
                if (CTC_NU > 0) {
                    ctc_output_input_jacobian(c->x, c->u, &c->p, Jyu);
                }
                outputs_done = 1;
            }
            for (k = 0; k < CTC_N; ++k) {
                s += Jy[r * CTC_N + k] * dx[k];
            }
            for (k = 0; k < CTC_NU; ++k) {
                s += Jyu[r * CTC_NU_A + k] * du[k];
            }
        } else {
            return i + 1;
        }
        dv_unknown[i] = s;
    }
    return 0;
}

/* The weighted RMS norm of `e` with the scale atol + rtol * max(|a|, |b|): the error measure
 * of `ctc simulate` (an error estimate is accepted when this is at most 1). */
static double ctc_core_norm(const ctc_core *c, const double *e, const double *a, const double *b)
{
    double s = 0.0;
    int i;
    for (i = 0; i < CTC_N; ++i) {
        double m = fabs(a[i]) > fabs(b[i]) ? fabs(a[i]) : fabs(b[i]);
        double q = e[i] / (c->atol + c->rtol * m);
        s += q * q;
    }
    return sqrt(s / CTC_N);
}

static int ctc_core_finite(const double *v)
{
    int i;
    for (i = 0; i < CTC_N; ++i) {
        if (!isfinite(v[i])) {
            return 0;
        }
    }
    return 1;
}

/* Integrates the states from c->time to `t_end` with the inputs held at their values, by the
 * Dormand-Prince 5(4) pair with error control (local extrapolation, first same as last).
 * Returns 0, 1 when the step size underflows or the step budget is spent, 2 when the
 * right-hand side is not finite (e.g. a singular mass matrix). */
static int ctc_core_integrate(ctc_core *c, double t_end)
{
    static const double a21 = 1.0 / 5.0;
    static const double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
    static const double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
    static const double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0,
                        a53 = 64448.0 / 6561.0, a54 = -212.0 / 729.0;
    static const double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                        a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
    static const double a71 = 35.0 / 384.0, a73 = 500.0 / 1113.0, a74 = 125.0 / 192.0,
                        a75 = -2187.0 / 6784.0, a76 = 11.0 / 84.0;
    static const double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                        e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
    double k1[CTC_N], k2[CTC_N], k3[CTC_N], k4[CTC_N], k5[CTC_N], k6[CTC_N], k7[CTC_N];
    double y[CTC_N], err[CTC_N];
    double t = c->time;
    double h = c->h;
    long steps = 0;
    int rejected = 0;
    int i;
    if (!(t_end > t)) {
        return 0;
    }
    ctc_rhs(c->x, c->u, &c->p, k1);
    if (!ctc_core_finite(k1)) {
        return 2;
    }
    if (!(h > 0.0)) {
        /* The starting step of Hairer, Norsett & Wanner (II.4): from the sizes of x and f. */
        double d0 = ctc_core_norm(c, c->x, c->x, c->x);
        double d1 = ctc_core_norm(c, k1, c->x, c->x);
        h = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    }
    while (t < t_end) {
        double hh, en, fac;
        int last = 0;
        if (steps++ >= CTC_MAX_STEPS) {
            return 1;
        }
        if (t + h >= t_end || t + 1.01 * h >= t_end) {
            hh = t_end - t;
            last = 1;
        } else {
            hh = h;
        }
        if (hh <= 1e-14 * (fabs(t) > 1.0 ? fabs(t) : 1.0)) {
            if (last) {
                break;
            }
            return 1;
        }
        for (i = 0; i < CTC_N; ++i) {
            y[i] = c->x[i] + hh * a21 * k1[i];
        }
        ctc_rhs(y, c->u, &c->p, k2);
        for (i = 0; i < CTC_N; ++i) {
            y[i] = c->x[i] + hh * (a31 * k1[i] + a32 * k2[i]);
        }
        ctc_rhs(y, c->u, &c->p, k3);
        for (i = 0; i < CTC_N; ++i) {
            y[i] = c->x[i] + hh * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
        }
        ctc_rhs(y, c->u, &c->p, k4);
        for (i = 0; i < CTC_N; ++i) {
            y[i] = c->x[i] + hh * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
        }
        ctc_rhs(y, c->u, &c->p, k5);
        for (i = 0; i < CTC_N; ++i) {
            y[i] = c->x[i]
                   + hh * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
        }
        ctc_rhs(y, c->u, &c->p, k6);
        for (i = 0; i < CTC_N; ++i) {
            y[i] = c->x[i]
                   + hh * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
        }
        ctc_rhs(y, c->u, &c->p, k7);
        for (i = 0; i < CTC_N; ++i) {
            err[i] = hh * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i]
                           + e7 * k7[i]);
        }
        en = ctc_core_norm(c, err, c->x, y);
        if (!isfinite(en) || !ctc_core_finite(k7)) {
            /* A non-finite trial: shrink the step, and give up when it cannot shrink. */
            h = 0.2 * hh;
            if (!(h > 1e-14 * (fabs(t) > 1.0 ? fabs(t) : 1.0))) {
                return 2;
            }
            continue;
        }
        fac = en > 0.0 ? 0.9 * pow(en, -0.2) : 5.0;
        fac = fac < 0.2 ? 0.2 : (fac > 5.0 ? 5.0 : fac);
        if (en <= 1.0) {
            double hn = hh * (rejected && fac > 1.0 ? 1.0 : fac);
            t = last ? t_end : t + hh;
            memcpy(c->x, y, sizeof y);
            memcpy(k1, k7, sizeof k7);
            c->steps += 1;
            rejected = 0;
            /* A step clamped to the end of the interval is not carried to the next one. */
            c->h = (last && hh < h) ? h : hn;
            h = hn;
        } else {
            /* After a rejection the step does not grow until a step is accepted. */
            rejected = 1;
            h = hh * (fac < 1.0 ? fac : 1.0);
        }
    }
    c->time = t_end;
    c->xd_valid = 0;
    return 0;
}

/* One Co-Simulation communication step (fmi2DoStep, fmi3DoStep): the states from time `t0`
 * over `h >= 0` with the inputs held. NULL on success, else why not, as a phrase the glue
 * prefixes with its function's name. */
static const char *ctc_core_step(ctc_core *c, double t0, double h)
{
    int r;
    if (!(h >= 0.0)) {
        return "negative step size";
    }
    c->time = t0;
    r = ctc_core_integrate(c, t0 + h);
    if (r == 0) {
        return NULL;
    }
    return r == 1 ? "the integrator's step size underflowed or it took more steps than allowed"
                  : "the derivatives are not finite";
}

/* FMU states (canGetAndSetFMUstate, canSerializeFMUstate): a state is a heap copy of the core,
 * its serialisation the copy's bytes. Each function returns 0 on success and -1 on a null
 * argument, a wrong size or no memory; the glue maps that to its standard's status. */

/* Copies the core into `*state` (allocated on first use, reused afterwards). */
static int ctc_state_get(const ctc_core *c, void **state)
{
    ctc_core *s;
    if (c == NULL || state == NULL) {
        return -1;
    }
    s = (ctc_core *)*state;
    if (s == NULL) {
        s = (ctc_core *)calloc(1, sizeof(ctc_core));
        if (s == NULL) {
            return -1;
        }
    }
    *s = *c;
    *state = s;
    return 0;
}

/* Restores the core from a state. */
static int ctc_state_set(ctc_core *c, const void *state)
{
    if (c == NULL || state == NULL) {
        return -1;
    }
    *c = *(const ctc_core *)state;
    return 0;
}

/* Frees a state and clears the caller's pointer. */
static int ctc_state_free(void **state)
{
    if (state == NULL) {
        return -1;
    }
    free(*state);
    *state = NULL;
    return 0;
}

/* The bytes of a serialised state. */
static int ctc_state_size(size_t *size)
{
    if (size == NULL) {
        return -1;
    }
    *size = sizeof(ctc_core);
    return 0;
}

/* Writes a state's bytes into `out` of `size` bytes (at least the state's size). */
static int ctc_state_serialize(const void *state, unsigned char *out, size_t size)
{
    if (state == NULL || out == NULL || size < sizeof(ctc_core)) {
        return -1;
    }
    memcpy(out, state, sizeof(ctc_core));
    return 0;
}

/* A new state from `size` serialised bytes (exactly the state's size). */
static int ctc_state_deserialize(const unsigned char *in, size_t size, void **state)
{
    ctc_core *s;
    if (in == NULL || state == NULL || size != sizeof(ctc_core)) {
        return -1;
    }
    s = (ctc_core *)calloc(1, sizeof(ctc_core));
    if (s == NULL) {
        return -1;
    }
    memcpy(s, in, sizeof(ctc_core));
    *state = s;
    return 0;
}

/* Every function of the glue is exported with default visibility. */
#if defined(__GNUC__)
#define CTC_EXPORT __attribute__((visibility("default")))
#else
#define CTC_EXPORT
#endif

/* Defines the six FMU-state functions of one standard over the ctc_state_* functions above:
 * the same in FMI 2 and FMI 3 but for names and types, so each glue expands this once.
 * INST is the glue's instance type (holding the core in member `core`), COMP its instance
 * handle, STATE the FMU-state handle, BYTE the serialised byte, STATUS the status type with
 * OK and ERROR; then the names of Get, Set, Free, SerializedSize, Serialize and Deserialize.
 * Each returns OK on success and ERROR on a null instance or a ctc_state_* failure. */
#define CTC_FMU_STATE_FUNCTIONS(INST, COMP, STATE, BYTE, STATUS, OK, ERROR, GET, SET, FREE,     \
                                SIZE, SERIALIZE, DESERIALIZE)                                  \
    CTC_EXPORT STATUS GET(COMP c, STATE *state)                                                \
    {                                                                                          \
        INST *m = (INST *)c;                                                                   \
        return (m != NULL && ctc_state_get(&m->core, state) == 0) ? OK : ERROR;                \
    }                                                                                          \
                                                                                               \
    CTC_EXPORT STATUS SET(COMP c, STATE state)                                                 \
    {                                                                                          \
        INST *m = (INST *)c;                                                                   \
        return (m != NULL && ctc_state_set(&m->core, state) == 0) ? OK : ERROR;                \
    }                                                                                          \
                                                                                               \
    CTC_EXPORT STATUS FREE(COMP c, STATE *state)                                               \
    {                                                                                          \
        return (c != NULL && ctc_state_free(state) == 0) ? OK : ERROR;                         \
    }                                                                                          \
                                                                                               \
    CTC_EXPORT STATUS SIZE(COMP c, STATE state, size_t *size)                                  \
    {                                                                                          \
        (void)state;                                                                           \
        return (c != NULL && ctc_state_size(size) == 0) ? OK : ERROR;                          \
    }                                                                                          \
                                                                                               \
    CTC_EXPORT STATUS SERIALIZE(COMP c, STATE state, BYTE serialized[], size_t size)           \
    {                                                                                          \
        return (c != NULL &&                                                                   \
                ctc_state_serialize(state, (unsigned char *)serialized, size) == 0)            \
                   ? OK                                                                        \
                   : ERROR;                                                                    \
    }                                                                                          \
                                                                                               \
    CTC_EXPORT STATUS DESERIALIZE(COMP c, const BYTE serialized[], size_t size, STATE *state)  \
    {                                                                                          \
        void *s = NULL;                                                                        \
        if (c == NULL || state == NULL ||                                                      \
            ctc_state_deserialize((const unsigned char *)serialized, size, &s) != 0) {         \
            return ERROR;                                                                      \
        }                                                                                      \
        *state = s;                                                                            \
        return OK;                                                                             \
    }

#endif /* CTC_FMU_CORE_H */
