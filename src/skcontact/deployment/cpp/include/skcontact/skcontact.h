/* skcontact C API: the contact classifier of a deployment bundle, one sample at a time.
 *
 * A bundle (a folder written by skcontact.deployment.export_bundle) holds the window model,
 * the channels, the onset rule, the decision schedule, the vote and the bad-sample policy.
 * A bundle decides with one classifier's vote or with an exit cascade (several classifiers at
 * increasing decision times; the first whose rule says stop decides, skc_decision.exit_index
 * says which). skc_create loads it; skc_update / skc_update_state take one sample at the
 * model's rate (200 Hz for the package's models) and say when a contact is decided;
 * skc_robot_tick takes every 1 kHz robot state and keeps the samples the model was trained
 * on.
 *
 * Real time: after skc_create, the update, tick, reset and status calls allocate nothing,
 * take no lock and do no I/O when the bundle's model is native (skc_realtime_safe() == 1;
 * a bundle with a TorchScript node runs libtorch, which allocates). No call raises or aborts:
 * bad samples are flagged and handled by the bundle's policy (skip / hold / abstain).
 */
#ifndef SKCONTACT_SKCONTACT_H
#define SKCONTACT_SKCONTACT_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#define SKC_API __declspec(dllexport)
#else
#define SKC_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Most classes a bundle may have (the decision's probability vector is inline). */
#define SKC_MAX_CLASSES 16
/* Joints of the robot state fields. */
#define SKC_N_JOINTS 7

/* Bad-sample flags (bit mask of skc_decision.flags, skc_status.last_flag). */
#define SKC_FLAG_SHAPE 1u /* a needed field missing (NULL) or a row of the wrong length */
#define SKC_FLAG_NAN 2u   /* a non-finite channel value */
#define SKC_FLAG_TIME 4u  /* a time stamp not after the previous one (or not finite) */
#define SKC_FLAG_GAP 8u   /* samples missing before this one */

/* Why a decision abstained (skc_decision.reason). */
#define SKC_REASON_NONE 0        /* a class was decided */
#define SKC_REASON_HISTORY 1     /* the first window reaches back before the first sample */
#define SKC_REASON_BAD_SAMPLE 2  /* policy "abstain": a replaced or filled sample in a window */
#define SKC_REASON_NOT_FINITE 3  /* the model output was not finite (or the model failed) */

/* Bad-sample policies (skc_create's policy argument; NULL: the bundle's). */
#define SKC_POLICY_SKIP "skip"
#define SKC_POLICY_HOLD "hold"
#define SKC_POLICY_ABSTAIN "abstain"

typedef struct skc_runtime skc_runtime;

/* One contact's decision, as skcontact.deployment.Decision. For an exit cascade the vote
 * is the deciding exit's (exit_index). */
typedef struct skc_decision {
    int class_index;                 /* index into the classes, -1 when abstaining */
    int n_classes;
    double proba[SKC_MAX_CLASSES];   /* vote scores over the predictions used (0 when abstaining) */
    int n_predictions;               /* predictions the vote read */
    double latency_ms;               /* onset to decision: samples * period + compute_ms */
    double compute_ms;               /* compute of the update call that decided (its window
                                        predictions, vote and rule) */
    double max_compute_ms;           /* slowest update call of the contact that predicted */
    int64_t onset_sample;            /* stream position (samples since create / reset) */
    int64_t decided_sample;
    unsigned flags;                  /* SKC_FLAG_* seen while classifying the contact */
    int reason;                      /* SKC_REASON_* */
    int exit_index;                  /* the exit that decided (0 for one classifier; an exit
                                        cascade's 0 ... skc_n_exits() - 1), -1 when abstaining */
} skc_decision;

/* One robot state: pointers to SKC_N_JOINTS doubles each (libfranka's RobotState arrays'
 * .data()); a field the bundle's channels do not use may be NULL, a used one that is NULL
 * flags the sample (SKC_FLAG_SHAPE). */
typedef struct skc_robot_state {
    const double *tau_J, *tau_J_d, *q, *q_d, *dq, *dq_d, *tau_ext;
} skc_robot_state;

/* The stream's state, as StreamingClassifier.status. */
typedef struct skc_status {
    int state;                 /* 0 waiting for an onset, 1 classifying, 2 decided */
    int64_t n_samples;         /* samples on the clock since create / reset */
    int predictions;           /* predictions of the current contact */
    unsigned last_flag;        /* SKC_FLAG_* of the latest update (0: none) */
    int64_t bad_samples[4];    /* counts per flag: shape, nan, time, gap */
    int contact_stuck;         /* the contact flag has been on longer than max_contact_ms */
    int64_t stuck_contacts;    /* how often that happened */
} skc_status;

/* Load a bundle folder. policy: NULL for the bundle's, or "skip" / "hold" / "abstain".
 * Returns NULL on failure with a message in error (error_size bytes, may be 0). */
SKC_API skc_runtime *skc_create(const char *bundle_dir, const char *policy, char *error,
                                size_t error_size);
SKC_API void skc_destroy(skc_runtime *runtime);
/* Forget the history and any contact in progress (a new stream). */
SKC_API void skc_reset(skc_runtime *runtime);

/* Take one sample at the model's rate: the model's channels (n_values of them), its
 * contact flag and, when has_time is non-zero, its time stamp in seconds (enables the time
 * and gap checks). Returns 1 and fills *decision when this sample brought a decision, else 0.
 * decision may be NULL. */
SKC_API int skc_update(skc_runtime *runtime, const double *channels, size_t n_values,
                       int contact, int has_time, double time, skc_decision *decision);
/* As skc_update, the channels computed from a robot state as the bundle defines them. */
SKC_API int skc_update_state(skc_runtime *runtime, const skc_robot_state *state, int contact,
                             int has_time, double time, skc_decision *decision);
/* Take one robot state at the robot's rate (1 kHz): every decimation-th tick (the first one
 * kept) goes to skc_update_state, the others return 0 at once. skc_reset restarts the count. */
SKC_API int skc_robot_tick(skc_runtime *runtime, const skc_robot_state *state, int contact,
                           int has_time, double time, skc_decision *decision);

SKC_API void skc_get_status(const skc_runtime *runtime, skc_status *status);
SKC_API int skc_n_classes(const skc_runtime *runtime);
/* The class name of an index (NULL when out of range); valid until skc_destroy. */
SKC_API const char *skc_class_name(const skc_runtime *runtime, int index);
SKC_API int skc_n_channels(const skc_runtime *runtime);
SKC_API double skc_period_ms(const skc_runtime *runtime);
SKC_API int skc_decimation(const skc_runtime *runtime);
/* 1 for an exit cascade bundle, 0 for one classifier's vote. */
SKC_API int skc_is_cascade(const skc_runtime *runtime);
/* The exits (1 for one classifier) and an exit's decision time after the onset in ms
 * (NaN out of range): a decision's exit_index indexes them. A cascade decides at exit k no
 * earlier than skc_exit_ms(k); one classifier's exit time is its full vote's (its early
 * rules may decide sooner). */
SKC_API int skc_n_exits(const skc_runtime *runtime);
SKC_API double skc_exit_ms(const skc_runtime *runtime, int index);
/* 1 when updates allocate nothing (no TorchScript node), else 0. */
SKC_API int skc_realtime_safe(const skc_runtime *runtime);
/* A static text for a SKC_REASON_* ("history", "bad sample in window", ...; "" for none). */
SKC_API const char *skc_reason_text(int reason);

#ifdef __cplusplus
}
#endif

#endif /* SKCONTACT_SKCONTACT_H */
