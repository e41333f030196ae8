/* The FMI 2.0 interface (Model Exchange and Co-Simulation) of a ctc-dynamics FMU, over the
 * core of ctc_fmu_core.h. The FMI 2.0 types below are declared here from the standard's
 * definitions (FMI 2.0.x, section 2.1: platform types, status, callbacks, event info); the
 * functions have the standard's names without prefix, as a binary FMU exports them.
 * Written for ctc-fmu (docs/fmu.md). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "ctc_fmu_core.h"

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
#define fmi2True 1
#define fmi2False 0

typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum {
    fmi2DoStepStatus,
    fmi2PendingStatus,
    fmi2LastSuccessfulTime,
    fmi2Terminated
} fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);

typedef struct {
    const fmi2CallbackLogger logger;
    const fmi2CallbackAllocateMemory allocateMemory;
    const fmi2CallbackFreeMemory freeMemory;
    const fmi2StepFinished stepFinished;
    const fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;

typedef struct {
    ctc_core core;
    fmi2Type type;
    fmi2CallbackLogger logger;
    fmi2CallbackFreeMemory free_memory;
    fmi2ComponentEnvironment env;
    int logging;
    int initialized;
    fmi2Status last_step;
    char name[128];
} ctc_instance2;

static void ctc_log(ctc_instance2 *m, fmi2Status status, const char *category, const char *msg)
{
    if (m->logger != NULL && (m->logging || status >= fmi2Error)) {
        m->logger(m->env, m->name, status, category, "%s", msg);
    }
}

/* Checks the parameters by the model's `require` conditions (its message on failure). */
static fmi2Status ctc_check_params(ctc_instance2 *m)
{
    int bad = ctc_validate(&m->core.p);
    if (bad != 0) {
        ctc_log(m, fmi2Error, "logStatusError", ctc_require_message(bad));
        return fmi2Error;
    }
    return fmi2OK;
}

CTC_EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }

CTC_EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

CTC_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                          size_t nCategories, const fmi2String categories[])
{
    (void)nCategories;
    (void)categories;
    if (c == NULL) {
        return fmi2Error;
    }
    ((ctc_instance2 *)c)->logging = loggingOn;
    return fmi2OK;
}

CTC_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                         fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                         const fmi2CallbackFunctions *functions,
                                         fmi2Boolean visible, fmi2Boolean loggingOn)
{
    ctc_instance2 *m;
    (void)fmuResourceLocation;
    (void)visible;
    if (fmuGUID == NULL || strcmp(fmuGUID, CTC_GUID) != 0) {
        if (functions != NULL && functions->logger != NULL) {
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                              "logStatusError", "the GUID does not match this FMU (%s)",
                              CTC_GUID);
        }
        return NULL;
    }
    if (functions != NULL && functions->allocateMemory != NULL) {
        m = (ctc_instance2 *)functions->allocateMemory(1, sizeof(ctc_instance2));
    } else {
        m = (ctc_instance2 *)calloc(1, sizeof(ctc_instance2));
    }
    if (m == NULL) {
        return NULL;
    }
    ctc_core_reset(&m->core);
    m->type = fmuType;
    m->logger = functions != NULL ? functions->logger : NULL;
    m->free_memory = functions != NULL ? functions->freeMemory : NULL;
    m->env = functions != NULL ? functions->componentEnvironment : NULL;
    m->logging = loggingOn;
    m->last_step = fmi2OK;
    if (instanceName != NULL) {
        strncpy(m->name, instanceName, sizeof m->name - 1);
    }
    return m;
}

CTC_EXPORT void fmi2FreeInstance(fmi2Component c)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    if (m == NULL) {
        return;
    }
    if (m->free_memory != NULL) {
        m->free_memory(m);
    } else {
        free(m);
    }
}

CTC_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                          fmi2Real tolerance, fmi2Real startTime,
                                          fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    (void)stopTimeDefined;
    (void)stopTime;
    if (m == NULL) {
        return fmi2Error;
    }
    /* A tolerance from the importer is the relative tolerance of the embedded integrator
     * (FMI 2.0, 4.2.1); the absolute tolerance stays CTC_ATOL. */
    if (toleranceDefined && tolerance > 0.0) {
        m->core.rtol = tolerance;
    }
    m->core.time = startTime;
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    return c == NULL ? fmi2Error : fmi2OK;
}

CTC_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    if (m == NULL) {
        return fmi2Error;
    }
    m->initialized = 1;
    return ctc_check_params(m);
}

CTC_EXPORT fmi2Status fmi2Terminate(fmi2Component c) { return c == NULL ? fmi2Error : fmi2OK; }

CTC_EXPORT fmi2Status fmi2Reset(fmi2Component c)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    if (m == NULL) {
        return fmi2Error;
    }
    ctc_core_reset(&m->core);
    m->initialized = 0;
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                  fmi2Real value[])
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    size_t i;
    if (m == NULL) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; ++i) {
        if (ctc_core_get(&m->core, vr[i], &value[i]) != 0) {
            ctc_log(m, fmi2Error, "logStatusError", "fmi2GetReal: unknown value reference");
            return fmi2Error;
        }
    }
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                  const fmi2Real value[])
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    size_t i;
    if (m == NULL) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; ++i) {
        int r = ctc_core_set(&m->core, vr[i], value[i]);
        if (r != 0) {
            ctc_log(m, fmi2Error, "logStatusError",
                    r == -1 ? "fmi2SetReal: unknown value reference"
                            : "fmi2SetReal: a derivative or an output cannot be set");
            return fmi2Error;
        }
    }
    if (m->initialized && nvr > 0) {
        return ctc_check_params(m);
    }
    return fmi2OK;
}

/* This FMU has Real variables only. */
static fmi2Status ctc_no_variables(fmi2Component c, size_t nvr)
{
    if (c == NULL) {
        return fmi2Error;
    }
    if (nvr > 0) {
        ctc_log((ctc_instance2 *)c, fmi2Error, "logStatusError",
                "this FMU has no Integer, Boolean or String variables");
        return fmi2Error;
    }
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return ctc_no_variables(c, nvr);
}

CTC_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     fmi2Boolean value[])
{
    (void)vr;
    (void)value;
    return ctc_no_variables(c, nvr);
}

CTC_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                    fmi2String value[])
{
    (void)vr;
    (void)value;
    return ctc_no_variables(c, nvr);
}

CTC_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return ctc_no_variables(c, nvr);
}

CTC_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2Boolean value[])
{
    (void)vr;
    (void)value;
    return ctc_no_variables(c, nvr);
}

CTC_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                    const fmi2String value[])
{
    (void)vr;
    (void)value;
    return ctc_no_variables(c, nvr);
}

/* FMU states: a copy of the core (canGetAndSetFMUstate, canSerializeFMUstate). */
CTC_FMU_STATE_FUNCTIONS(ctc_instance2, fmi2Component, fmi2FMUstate, fmi2Byte, fmi2Status, fmi2OK,
                        fmi2Error, fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate,
                        fmi2SerializedFMUstateSize, fmi2SerializeFMUstate, fmi2DeSerializeFMUstate)

CTC_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                   const fmi2ValueReference vUnknown_ref[],
                                                   size_t nUnknown,
                                                   const fmi2ValueReference vKnown_ref[],
                                                   size_t nKnown, const fmi2Real dvKnown[],
                                                   fmi2Real dvUnknown[])
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    size_t bad;
    if (m == NULL) {
        return fmi2Error;
    }
    bad = ctc_core_directional(&m->core, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown,
                               dvUnknown);
    if (bad != 0) {
        ctc_log(m, fmi2Error, "logStatusError",
                "fmi2GetDirectionalDerivative: the unknowns must be derivatives or states and "
                "the knowns states or inputs");
        return fmi2Error;
    }
    return fmi2OK;
}

/* Model Exchange. The models have no events (docs/fmu.md). */
CTC_EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { return c == NULL ? fmi2Error : fmi2OK; }

CTC_EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info)
{
    if (c == NULL || info == NULL) {
        return fmi2Error;
    }
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    return c == NULL ? fmi2Error : fmi2OK;
}

CTC_EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c,
                                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                                  fmi2Boolean *enterEventMode,
                                                  fmi2Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL) {
        return fmi2Error;
    }
    if (enterEventMode != NULL) {
        *enterEventMode = fmi2False;
    }
    if (terminateSimulation != NULL) {
        *terminateSimulation = fmi2False;
    }
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    if (m == NULL) {
        return fmi2Error;
    }
    m->core.time = time;
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    if (m == NULL || nx != (size_t)CTC_N) {
        return fmi2Error;
    }
    memcpy(m->core.x, x, sizeof m->core.x);
    m->core.xd_valid = 0;
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    const double *xd;
    if (m == NULL || nx != (size_t)CTC_N) {
        return fmi2Error;
    }
    xd = ctc_core_derivatives(&m->core);
    if (!ctc_core_finite(xd)) {
        ctc_log(m, fmi2Error, "logStatusError",
                "the derivatives are not finite (is the mass matrix singular at these "
                "parameters?)");
        return fmi2Error;
    }
    memcpy(derivatives, xd, sizeof m->core.xd);
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[],
                                             size_t ni)
{
    (void)eventIndicators;
    return (c == NULL || ni != 0) ? fmi2Error : fmi2OK;
}

CTC_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    if (m == NULL || nx != (size_t)CTC_N) {
        return fmi2Error;
    }
    memcpy(x, m->core.x, sizeof m->core.x);
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[],
                                                        size_t nx)
{
    size_t i;
    if (c == NULL || nx != (size_t)CTC_N) {
        return fmi2Error;
    }
    for (i = 0; i < nx; ++i) {
        x_nominal[i] = 1.0;
    }
    return fmi2OK;
}

/* Co-Simulation. */
CTC_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                  size_t nvr, const fmi2Integer order[],
                                                  const fmi2Real value[])
{
    (void)vr;
    (void)order;
    (void)value;
    if (c == NULL) {
        return fmi2Error;
    }
    if (nvr > 0) {
        ctc_log((ctc_instance2 *)c, fmi2Error, "logStatusError",
                "inputs are held constant over a step (canInterpolateInputs=false)");
        return fmi2Error;
    }
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                   size_t nvr, const fmi2Integer order[],
                                                   fmi2Real value[])
{
    (void)vr;
    (void)order;
    (void)value;
    if (c == NULL) {
        return fmi2Error;
    }
    if (nvr > 0) {
        ctc_log((ctc_instance2 *)c, fmi2Error, "logStatusError",
                "output derivatives are not provided (maxOutputDerivativeOrder=0)");
        return fmi2Error;
    }
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                 fmi2Real communicationStepSize,
                                 fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    const char *why;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (m == NULL) {
        return fmi2Error;
    }
    why = ctc_core_step(&m->core, currentCommunicationPoint, communicationStepSize);
    if (why != NULL) {
        char msg[128];
        snprintf(msg, sizeof msg, "fmi2DoStep: %s", why);
        ctc_log(m, fmi2Error, "logStatusError", msg);
        m->last_step = fmi2Error;
        return fmi2Error;
    }
    m->last_step = fmi2OK;
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return c == NULL ? fmi2Error : fmi2OK; }

CTC_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    if (m == NULL || value == NULL || s != fmi2DoStepStatus) {
        return fmi2Discard;
    }
    *value = m->last_step;
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    if (m == NULL || value == NULL || s != fmi2LastSuccessfulTime) {
        return fmi2Discard;
    }
    *value = m->core.time;
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2Integer *value)
{
    (void)c;
    (void)s;
    (void)value;
    return fmi2Discard;
}

CTC_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2Boolean *value)
{
    ctc_instance2 *m = (ctc_instance2 *)c;
    if (m == NULL || value == NULL || s != fmi2Terminated) {
        return fmi2Discard;
    }
    *value = fmi2False;
    return fmi2OK;
}

CTC_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                          fmi2String *value)
{
    (void)c;
    (void)s;
    (void)value;
    return fmi2Discard;
}
