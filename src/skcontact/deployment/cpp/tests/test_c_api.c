/* The C API from C: a clear error for a missing bundle and a bad policy; a bundle streamed
 * through skc_robot_tick at 1 kHz decides on the kept ticks only, each decision at one of
 * the bundle's exits (exit 0 for one classifier; a cascade's no earlier than its time). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "skcontact/skcontact.h"

static int failures = 0;
static void expect(int ok, const char *what) {
    if (!ok) {
        fprintf(stderr, "FAILED: %s\n", what);
        ++failures;
    }
}

int main(int argc, char **argv) {
    char error[512];
    skc_runtime *missing;
    skc_runtime *bad_policy;
    skc_runtime *runtime;
    double joints[7][7];
    skc_robot_state state;
    skc_decision decision;
    skc_status status;
    int tick, decisions = 0, decimation, s, j, n_exits, k;
    if (argc != 2) {
        fprintf(stderr, "usage: %s BUNDLE\n", argv[0]);
        return 2;
    }
    missing = skc_create("/nonexistent/bundle", NULL, error, sizeof error);
    expect(missing == NULL && strstr(error, "manifest.json") != NULL,
           "a missing bundle names manifest.json");
    bad_policy = skc_create(argv[1], "drop", error, sizeof error);
    expect(bad_policy == NULL && strstr(error, "'skip', 'hold' or 'abstain'") != NULL,
           "a bad policy names the choices");
    runtime = skc_create(argv[1], NULL, error, sizeof error);
    if (runtime == NULL) {
        fprintf(stderr, "skc_create: %s\n", error);
        return 1;
    }
    expect(skc_n_classes(runtime) >= 2 && skc_class_name(runtime, 0) != NULL, "class names");
    expect(skc_class_name(runtime, skc_n_classes(runtime)) == NULL, "no name out of range");
    expect(skc_realtime_safe(runtime) == 1, "a native bundle is real-time safe");
    n_exits = skc_n_exits(runtime);
    expect(n_exits >= 1 && (skc_is_cascade(runtime) || n_exits == 1), "one exit, or a cascade's");
    for (k = 1; k < n_exits; ++k)
        expect(skc_exit_ms(runtime, k) > skc_exit_ms(runtime, k - 1), "increasing exit times");
    expect(skc_exit_ms(runtime, 0) > 0 && isnan(skc_exit_ms(runtime, n_exits)), "exit times");
    decimation = skc_decimation(runtime);
    expect(decimation >= 1, "a decimation");
    memset(&state, 0, sizeof state);
    state.tau_J = joints[0];
    state.tau_J_d = joints[1];
    state.q = joints[2];
    state.q_d = joints[3];
    state.dq = joints[4];
    state.dq_d = joints[5];
    state.tau_ext = joints[6];
    for (tick = 0; tick < 20000; ++tick) {
        int contact = (tick / decimation) % 150 >= 70 && (tick / decimation) % 150 < 130;
        int decided;
        for (s = 0; s < 7; ++s)
            for (j = 0; j < 7; ++j) joints[s][j] = cos(0.01 * tick + s + j) * (contact ? 3.0 : 1.0);
        decided = skc_robot_tick(runtime, &state, contact, 1, tick * 0.001, &decision);
        if (decided) {
            ++decisions;
            expect(tick % decimation == 0, "decisions come on kept ticks");
            expect(decision.class_index >= -1 && decision.class_index < skc_n_classes(runtime),
                   "a class index");
            expect(decision.onset_sample <= decision.decided_sample, "onset before decision");
            if (decision.class_index >= 0)
                expect(decision.exit_index >= 0 && decision.exit_index < n_exits &&
                           (!skc_is_cascade(runtime) ||
                            decision.latency_ms >=
                                skc_exit_ms(runtime, decision.exit_index) - 1e-9),
                       "a decision at one of the exits (a cascade's no earlier than its time)");
            else
                expect(decision.exit_index == -1, "an abstention names no exit");
        }
    }
    skc_get_status(runtime, &status);
    expect(status.n_samples == (20000 + decimation - 1) / decimation, "one sample per kept tick");
    expect(status.bad_samples[0] + status.bad_samples[1] + status.bad_samples[2] +
               status.bad_samples[3] == 0, "no bad samples in a clean stream");
    expect(decisions >= 20, "contacts decided");
    skc_reset(runtime);
    skc_get_status(runtime, &status);
    expect(status.n_samples == 0 && status.state == 0, "reset");
    expect(strcmp(skc_reason_text(SKC_REASON_HISTORY), "history") == 0, "reason text");
    skc_destroy(runtime);
    if (failures) return 1;
    printf("ok: %d decisions, %d exit(s)\n", decisions, n_exits);
    return 0;
}
