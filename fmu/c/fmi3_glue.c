/* The FMI 3.0 interface (Model Exchange and Co-Simulation) of a ctc-dynamics FMU, over the
 * core of ctc_fmu_core.h. The FMI 3.0 types below are declared here from the standard's
 * definitions (FMI 3.0, section 2.2: platform types, status, callbacks); the functions have
 * the standard's names without prefix, as a binary FMU exports them. The FMU has Float64
 * variables only, no clocks and no events. Written for ctc-fmu (docs/fmu.md). */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "ctc_fmu_core.h"

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef void *fmi3FMUState;
typedef uint32_t fmi3ValueReference;
typedef float fmi3Float32;
typedef double fmi3Float64;
typedef int8_t fmi3Int8;
typedef uint8_t fmi3UInt8;
typedef int16_t fmi3Int16;
typedef uint16_t fmi3UInt16;
typedef int32_t fmi3Int32;
typedef uint32_t fmi3UInt32;
typedef int64_t fmi3Int64;
typedef uint64_t fmi3UInt64;
typedef bool fmi3Boolean;
typedef char fmi3Char;
typedef const fmi3Char *fmi3String;
typedef uint8_t fmi3Byte;
typedef const fmi3Byte *fmi3Binary;
typedef bool fmi3Clock;

typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef enum {
    fmi3Independent,
    fmi3Constant,
    fmi3Fixed,
    fmi3Tunable,
    fmi3Discrete,
    fmi3Dependent
} fmi3DependencyKind;
typedef enum {
    fmi3IntervalNotYetKnown,
    fmi3IntervalUnchanged,
    fmi3IntervalChanged
} fmi3IntervalQualifier;

typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String,
                                       fmi3String);
typedef void (*fmi3ClockUpdateCallback)(fmi3InstanceEnvironment);
typedef void (*fmi3IntermediateUpdateCallback)(fmi3InstanceEnvironment, fmi3Float64, fmi3Boolean,
                                               fmi3Boolean, fmi3Boolean, fmi3Boolean,
                                               fmi3Boolean *, fmi3Float64 *);
typedef void (*fmi3LockPreemptionCallback)(void);
typedef void (*fmi3UnlockPreemptionCallback)(void);

typedef struct {
    ctc_core core;
    int cosim;
    fmi3LogMessageCallback logger;
    fmi3InstanceEnvironment env;
    int logging;
    int initialized;
} ctc_instance3;

static void ctc_log3(ctc_instance3 *m, fmi3Status status, const char *msg)
{
    if (m->logger != NULL && (m->logging || status >= fmi3Error)) {
        m->logger(m->env, status, status >= fmi3Error ? "logStatusError" : "logEvents", msg);
    }
}

static fmi3Status ctc_check_params3(ctc_instance3 *m)
{
    int bad = ctc_validate(&m->core.p);
    if (bad != 0) {
        ctc_log3(m, fmi3Error, ctc_require_message(bad));
        return fmi3Error;
    }
    return fmi3OK;
}

static ctc_instance3 *ctc_new3(fmi3String token, fmi3Boolean loggingOn,
                               fmi3InstanceEnvironment env, fmi3LogMessageCallback logger,
                               int cosim)
{
    ctc_instance3 *m;
    if (token == NULL || strcmp(token, CTC_GUID) != 0) {
        if (logger != NULL) {
            logger(env, fmi3Error, "logStatusError",
                   "the instantiation token does not match this FMU");
        }
        return NULL;
    }
    m = (ctc_instance3 *)calloc(1, sizeof(ctc_instance3));
    if (m == NULL) {
        return NULL;
    }
    ctc_core_reset(&m->core);
    m->cosim = cosim;
    m->logger = logger;
    m->env = env;
    m->logging = loggingOn;
    return m;
}

CTC_EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

CTC_EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn,
                                          size_t nCategories, const fmi3String categories[])
{
    (void)nCategories;
    (void)categories;
    if (instance == NULL) {
        return fmi3Error;
    }
    ((ctc_instance3 *)instance)->logging = loggingOn;
    return fmi3OK;
}

CTC_EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                                     fmi3String instantiationToken,
                                                     fmi3String resourcePath,
                                                     fmi3Boolean visible, fmi3Boolean loggingOn,
                                                     fmi3InstanceEnvironment instanceEnvironment,
                                                     fmi3LogMessageCallback logMessage)
{
    (void)instanceName;
    (void)resourcePath;
    (void)visible;
    return ctc_new3(instantiationToken, loggingOn, instanceEnvironment, logMessage, 0);
}

CTC_EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)instanceName;
    (void)resourcePath;
    (void)visible;
    (void)eventModeUsed;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    return ctc_new3(instantiationToken, loggingOn, instanceEnvironment, logMessage, 1);
}

CTC_EXPORT fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    if (logMessage != NULL) {
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "this FMU does not provide Scheduled Execution");
    }
    return NULL;
}

CTC_EXPORT void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

CTC_EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance instance,
                                                  fmi3Boolean toleranceDefined,
                                                  fmi3Float64 tolerance, fmi3Float64 startTime,
                                                  fmi3Boolean stopTimeDefined,
                                                  fmi3Float64 stopTime)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (m == NULL) {
        return fmi3Error;
    }
    /* The importer's tolerance is the embedded integrator's relative tolerance. */
    if (toleranceDefined && tolerance > 0.0) {
        m->core.rtol = tolerance;
    }
    m->core.time = startTime;
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    if (m == NULL) {
        return fmi3Error;
    }
    m->initialized = 1;
    return ctc_check_params3(m);
}

CTC_EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    return instance == NULL ? fmi3Error : fmi3OK;
}

CTC_EXPORT fmi3Status fmi3Terminate(fmi3Instance instance)
{
    return instance == NULL ? fmi3Error : fmi3OK;
}

CTC_EXPORT fmi3Status fmi3Reset(fmi3Instance instance)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    if (m == NULL) {
        return fmi3Error;
    }
    ctc_core_reset(&m->core);
    m->initialized = 0;
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[],
                                     size_t nValueReferences, fmi3Float64 values[],
                                     size_t nValues)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    size_t i;
    if (m == NULL || nValues < nValueReferences) {
        return fmi3Error;
    }
    for (i = 0; i < nValueReferences; ++i) {
        if (ctc_core_get(&m->core, vr[i], &values[i]) != 0) {
            ctc_log3(m, fmi3Error, "fmi3GetFloat64: unknown value reference");
            return fmi3Error;
        }
    }
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[],
                                     size_t nValueReferences, const fmi3Float64 values[],
                                     size_t nValues)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    size_t i;
    if (m == NULL || nValues < nValueReferences) {
        return fmi3Error;
    }
    for (i = 0; i < nValueReferences; ++i) {
        int r = ctc_core_set(&m->core, vr[i], values[i]);
        if (r != 0) {
            ctc_log3(m, fmi3Error,
                     r == -1 ? "fmi3SetFloat64: unknown value reference"
                             : "fmi3SetFloat64: a derivative, an output or the time cannot "
                               "be set");
            return fmi3Error;
        }
    }
    if (m->initialized && nValueReferences > 0) {
        return ctc_check_params3(m);
    }
    return fmi3OK;
}

/* The other types: this FMU has no such variables. */
static fmi3Status ctc_none3(fmi3Instance instance, size_t n)
{
    if (instance == NULL) {
        return fmi3Error;
    }
    if (n > 0) {
        ctc_log3((ctc_instance3 *)instance, fmi3Error,
                 "this FMU has Float64 variables only");
        return fmi3Error;
    }
    return fmi3OK;
}

#define CTC_NONE_GET(NAME, T)                                                                 \
    CTC_EXPORT fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[],         \
                               size_t nValueReferences, T values[], size_t nValues)          \
    {                                                                                         \
        (void)vr;                                                                             \
        (void)values;                                                                         \
        (void)nValues;                                                                        \
        return ctc_none3(instance, nValueReferences);                                         \
    }
#define CTC_NONE_SET(NAME, T)                                                                 \
    CTC_EXPORT fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference vr[],         \
                               size_t nValueReferences, const T values[], size_t nValues)    \
    {                                                                                         \
        (void)vr;                                                                             \
        (void)values;                                                                         \
        (void)nValues;                                                                        \
        return ctc_none3(instance, nValueReferences);                                         \
    }

CTC_NONE_GET(fmi3GetFloat32, fmi3Float32)
CTC_NONE_GET(fmi3GetInt8, fmi3Int8)
CTC_NONE_GET(fmi3GetUInt8, fmi3UInt8)
CTC_NONE_GET(fmi3GetInt16, fmi3Int16)
CTC_NONE_GET(fmi3GetUInt16, fmi3UInt16)
CTC_NONE_GET(fmi3GetInt32, fmi3Int32)
CTC_NONE_GET(fmi3GetUInt32, fmi3UInt32)
CTC_NONE_GET(fmi3GetInt64, fmi3Int64)
CTC_NONE_GET(fmi3GetUInt64, fmi3UInt64)
CTC_NONE_GET(fmi3GetBoolean, fmi3Boolean)
CTC_NONE_GET(fmi3GetString, fmi3String)
CTC_NONE_SET(fmi3SetFloat32, fmi3Float32)
CTC_NONE_SET(fmi3SetInt8, fmi3Int8)
CTC_NONE_SET(fmi3SetUInt8, fmi3UInt8)
CTC_NONE_SET(fmi3SetInt16, fmi3Int16)
CTC_NONE_SET(fmi3SetUInt16, fmi3UInt16)
CTC_NONE_SET(fmi3SetInt32, fmi3Int32)
CTC_NONE_SET(fmi3SetUInt32, fmi3UInt32)
CTC_NONE_SET(fmi3SetInt64, fmi3Int64)
CTC_NONE_SET(fmi3SetUInt64, fmi3UInt64)
CTC_NONE_SET(fmi3SetBoolean, fmi3Boolean)
CTC_NONE_SET(fmi3SetString, fmi3String)

CTC_EXPORT fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[],
                                    size_t nValueReferences, size_t valueSizes[],
                                    fmi3Binary values[], size_t nValues)
{
    (void)vr;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[],
                                    size_t nValueReferences, const size_t valueSizes[],
                                    const fmi3Binary values[], size_t nValues)
{
    (void)vr;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nValueReferences, fmi3Clock values[])
{
    (void)vr;
    (void)values;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nValueReferences, const fmi3Clock values[])
{
    (void)vr;
    (void)values;
    return ctc_none3(instance, nValueReferences);
}

/* Variable dependencies are in modelDescription.xml; at run time none are reported. */
CTC_EXPORT fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                                          fmi3ValueReference valueReference,
                                                          size_t *nDependencies)
{
    (void)valueReference;
    if (instance == NULL || nDependencies == NULL) {
        return fmi3Error;
    }
    *nDependencies = 0;
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3GetVariableDependencies(
    fmi3Instance instance, fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
    fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
    fmi3DependencyKind dependencyKinds[], size_t nDependencies)
{
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    return (instance == NULL || nDependencies != 0) ? fmi3Error : fmi3OK;
}

/* FMU states: a copy of the core (canGetAndSetFMUstate, canSerializeFMUstate). */
CTC_FMU_STATE_FUNCTIONS(ctc_instance3, fmi3Instance, fmi3FMUState, fmi3Byte, fmi3Status, fmi3OK,
                        fmi3Error, fmi3GetFMUState, fmi3SetFMUState, fmi3FreeFMUState,
                        fmi3SerializedFMUStateSize, fmi3SerializeFMUState, fmi3DeserializeFMUState)

CTC_EXPORT fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance,
                                                   const fmi3ValueReference unknowns[],
                                                   size_t nUnknowns,
                                                   const fmi3ValueReference knowns[],
                                                   size_t nKnowns, const fmi3Float64 seed[],
                                                   size_t nSeed, fmi3Float64 sensitivity[],
                                                   size_t nSensitivity)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    if (m == NULL || nSeed != nKnowns || nSensitivity != nUnknowns) {
        return fmi3Error;
    }
    if (ctc_core_directional(&m->core, unknowns, nUnknowns, knowns, nKnowns, seed,
                             sensitivity) != 0) {
        ctc_log3(m, fmi3Error,
                 "fmi3GetDirectionalDerivative: the unknowns must be derivatives or states and "
                 "the knowns states or inputs");
        return fmi3Error;
    }
    return fmi3OK;
}

/* The adjoint: sensitivity_j = sum_i seed_i d unknown_i / d known_j, one known at a time. */
CTC_EXPORT fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance,
                                               const fmi3ValueReference unknowns[],
                                               size_t nUnknowns,
                                               const fmi3ValueReference knowns[], size_t nKnowns,
                                               const fmi3Float64 seed[], size_t nSeed,
                                               fmi3Float64 sensitivity[], size_t nSensitivity)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    double col[2 * CTC_N];
    size_t i, j;
    if (m == NULL || nSeed != nUnknowns || nSensitivity != nKnowns || nUnknowns > 2 * CTC_N) {
        return fmi3Error;
    }
    for (j = 0; j < nKnowns; ++j) {
        const double one = 1.0;
        double s = 0.0;
        if (ctc_core_directional(&m->core, unknowns, nUnknowns, &knowns[j], 1, &one, col) != 0) {
            ctc_log3(m, fmi3Error, "fmi3GetAdjointDerivative: unsupported variables");
            return fmi3Error;
        }
        for (i = 0; i < nUnknowns; ++i) {
            s += seed[i] * col[i];
        }
        sensitivity[j] = s;
    }
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    return ctc_none3(instance, 1);
}

CTC_EXPORT fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    return ctc_none3(instance, 1);
}

/* No clocks. */
CTC_EXPORT fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                             size_t nValueReferences, fmi3Float64 intervals[],
                                             fmi3IntervalQualifier qualifiers[])
{
    (void)vr;
    (void)intervals;
    (void)qualifiers;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                              size_t nValueReferences, fmi3UInt64 counters[],
                                              fmi3UInt64 resolutions[],
                                              fmi3IntervalQualifier qualifiers[])
{
    (void)vr;
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                          size_t nValueReferences, fmi3Float64 shifts[])
{
    (void)vr;
    (void)shifts;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                           size_t nValueReferences, fmi3UInt64 counters[],
                                           fmi3UInt64 resolutions[])
{
    (void)vr;
    (void)counters;
    (void)resolutions;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                             size_t nValueReferences,
                                             const fmi3Float64 intervals[])
{
    (void)vr;
    (void)intervals;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                              size_t nValueReferences,
                                              const fmi3UInt64 counters[],
                                              const fmi3UInt64 resolutions[])
{
    (void)vr;
    (void)counters;
    (void)resolutions;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                          size_t nValueReferences, const fmi3Float64 shifts[])
{
    (void)vr;
    (void)shifts;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                           size_t nValueReferences, const fmi3UInt64 counters[],
                                           const fmi3UInt64 resolutions[])
{
    (void)vr;
    (void)counters;
    (void)resolutions;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    return instance == NULL ? fmi3Error : fmi3OK;
}

CTC_EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance,
                                               fmi3Boolean *discreteStatesNeedUpdate,
                                               fmi3Boolean *terminateSimulation,
                                               fmi3Boolean *nominalsOfContinuousStatesChanged,
                                               fmi3Boolean *valuesOfContinuousStatesChanged,
                                               fmi3Boolean *nextEventTimeDefined,
                                               fmi3Float64 *nextEventTime)
{
    if (instance == NULL) {
        return fmi3Error;
    }
    if (discreteStatesNeedUpdate != NULL) {
        *discreteStatesNeedUpdate = false;
    }
    if (terminateSimulation != NULL) {
        *terminateSimulation = false;
    }
    if (nominalsOfContinuousStatesChanged != NULL) {
        *nominalsOfContinuousStatesChanged = false;
    }
    if (valuesOfContinuousStatesChanged != NULL) {
        *valuesOfContinuousStatesChanged = false;
    }
    if (nextEventTimeDefined != NULL) {
        *nextEventTimeDefined = false;
    }
    if (nextEventTime != NULL) {
        *nextEventTime = 0.0;
    }
    return fmi3OK;
}

/* Model Exchange. */
CTC_EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    return instance == NULL ? fmi3Error : fmi3OK;
}

CTC_EXPORT fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                                  fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                                  fmi3Boolean *enterEventMode,
                                                  fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    if (instance == NULL) {
        return fmi3Error;
    }
    if (enterEventMode != NULL) {
        *enterEventMode = false;
    }
    if (terminateSimulation != NULL) {
        *terminateSimulation = false;
    }
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    if (m == NULL) {
        return fmi3Error;
    }
    m->core.time = time;
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance instance,
                                              const fmi3Float64 continuousStates[],
                                              size_t nContinuousStates)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    if (m == NULL || nContinuousStates != (size_t)CTC_N) {
        return fmi3Error;
    }
    memcpy(m->core.x, continuousStates, sizeof m->core.x);
    m->core.xd_valid = 0;
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance,
                                                        fmi3Float64 derivatives[],
                                                        size_t nContinuousStates)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    const double *xd;
    if (m == NULL || nContinuousStates != (size_t)CTC_N) {
        return fmi3Error;
    }
    xd = ctc_core_derivatives(&m->core);
    if (!ctc_core_finite(xd)) {
        ctc_log3(m, fmi3Error,
                 "the derivatives are not finite (is the mass matrix singular at these "
                 "parameters?)");
        return fmi3Error;
    }
    memcpy(derivatives, xd, sizeof m->core.xd);
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance instance,
                                             fmi3Float64 eventIndicators[],
                                             size_t nEventIndicators)
{
    (void)eventIndicators;
    return (instance == NULL || nEventIndicators != 0) ? fmi3Error : fmi3OK;
}

CTC_EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance instance,
                                              fmi3Float64 continuousStates[],
                                              size_t nContinuousStates)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    if (m == NULL || nContinuousStates != (size_t)CTC_N) {
        return fmi3Error;
    }
    memcpy(continuousStates, m->core.x, sizeof m->core.x);
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance,
                                                        fmi3Float64 nominals[],
                                                        size_t nContinuousStates)
{
    size_t i;
    if (instance == NULL || nContinuousStates != (size_t)CTC_N) {
        return fmi3Error;
    }
    for (i = 0; i < nContinuousStates; ++i) {
        nominals[i] = 1.0;
    }
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance,
                                                     size_t *nEventIndicators)
{
    if (instance == NULL || nEventIndicators == NULL) {
        return fmi3Error;
    }
    *nEventIndicators = 0;
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance,
                                                      size_t *nContinuousStates)
{
    if (instance == NULL || nContinuousStates == NULL) {
        return fmi3Error;
    }
    *nContinuousStates = (size_t)CTC_N;
    return fmi3OK;
}

/* Co-Simulation. */
CTC_EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    return instance == NULL ? fmi3Error : fmi3OK;
}

CTC_EXPORT fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                               const fmi3ValueReference vr[],
                                               size_t nValueReferences,
                                               const fmi3Int32 orders[], fmi3Float64 values[],
                                               size_t nValues)
{
    (void)vr;
    (void)orders;
    (void)values;
    (void)nValues;
    return ctc_none3(instance, nValueReferences);
}

CTC_EXPORT fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                                 fmi3Float64 communicationStepSize,
                                 fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                 fmi3Boolean *eventHandlingNeeded,
                                 fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                                 fmi3Float64 *lastSuccessfulTime)
{
    ctc_instance3 *m = (ctc_instance3 *)instance;
    const char *why;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (m == NULL) {
        return fmi3Error;
    }
    if (eventHandlingNeeded != NULL) {
        *eventHandlingNeeded = false;
    }
    if (terminateSimulation != NULL) {
        *terminateSimulation = false;
    }
    if (earlyReturn != NULL) {
        *earlyReturn = false;
    }
    why = ctc_core_step(&m->core, currentCommunicationPoint, communicationStepSize);
    if (lastSuccessfulTime != NULL) {
        *lastSuccessfulTime = m->core.time;
    }
    if (why != NULL) {
        char msg[128];
        snprintf(msg, sizeof msg, "fmi3DoStep: %s", why);
        ctc_log3(m, fmi3Error, msg);
        return fmi3Error;
    }
    return fmi3OK;
}

CTC_EXPORT fmi3Status fmi3ActivateModelPartition(fmi3Instance instance,
                                                 fmi3ValueReference clockReference,
                                                 fmi3Float64 activationTime)
{
    (void)clockReference;
    (void)activationTime;
    return ctc_none3(instance, 1);
}
