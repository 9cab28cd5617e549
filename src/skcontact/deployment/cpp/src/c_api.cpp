// The C API (include/skcontact/skcontact.h) over skcontact::Runtime.
#include <cmath>
#include <cstring>
#include <exception>
#include <optional>
#include <string>

#include "skcontact/runtime.hpp"
#include "skcontact/skcontact.h"

struct skc_runtime {
    explicit skc_runtime(const std::string &dir, const skcontact::Options &options)
        : runtime(dir, options), decimator(runtime) {}
    skcontact::Runtime runtime;
    skcontact::RobotStateDecimator decimator;
};

namespace {
void copy_error(const char *message, char *error, size_t size) {
    if (error == nullptr || size == 0) return;
    std::strncpy(error, message, size - 1);
    error[size - 1] = '\0';
}

std::optional<double> stamp(int has_time, double time) {
    return has_time ? std::optional<double>(time) : std::nullopt;
}
}  // namespace

extern "C" {

skc_runtime *skc_create(const char *bundle_dir, const char *policy, char *error,
                        size_t error_size) {
    copy_error("", error, error_size);
    if (bundle_dir == nullptr) {
        copy_error("skc_create: bundle_dir is NULL", error, error_size);
        return nullptr;
    }
    try {
        skcontact::Options options;
        if (policy != nullptr) options.policy = skcontact::parse_policy(policy);
        return new skc_runtime(bundle_dir, options);
    } catch (const std::exception &e) {
        copy_error(e.what(), error, error_size);
    } catch (...) {
        copy_error("skc_create: unknown error", error, error_size);
    }
    return nullptr;
}

void skc_destroy(skc_runtime *runtime) { delete runtime; }

void skc_reset(skc_runtime *runtime) {
    if (runtime == nullptr) return;
    runtime->runtime.reset();
    runtime->decimator.reset();
}

int skc_update(skc_runtime *runtime, const double *channels, size_t n_values, int contact,
               int has_time, double time, skc_decision *decision) {
    if (runtime == nullptr) return 0;
    return runtime->runtime.update(channels, n_values, contact != 0, stamp(has_time, time),
                                   decision) ? 1 : 0;
}

int skc_update_state(skc_runtime *runtime, const skc_robot_state *state, int contact,
                     int has_time, double time, skc_decision *decision) {
    if (runtime == nullptr) return 0;
    const skc_robot_state none{};
    return runtime->runtime.update(state ? *state : none, contact != 0, stamp(has_time, time),
                                   decision) ? 1 : 0;
}

int skc_robot_tick(skc_runtime *runtime, const skc_robot_state *state, int contact,
                   int has_time, double time, skc_decision *decision) {
    if (runtime == nullptr) return 0;
    const skc_robot_state none{};
    return runtime->decimator.tick(state ? *state : none, contact != 0, stamp(has_time, time),
                                   decision) ? 1 : 0;
}

void skc_get_status(const skc_runtime *runtime, skc_status *status) {
    if (runtime == nullptr || status == nullptr) return;
    *status = runtime->runtime.status();
}

int skc_n_classes(const skc_runtime *runtime) {
    return runtime ? static_cast<int>(runtime->runtime.classes().size()) : 0;
}

const char *skc_class_name(const skc_runtime *runtime, int index) {
    if (runtime == nullptr || index < 0 || index >= skc_n_classes(runtime)) return nullptr;
    return runtime->runtime.classes()[index].c_str();
}

int skc_n_channels(const skc_runtime *runtime) { return runtime ? runtime->runtime.n_channels() : 0; }
double skc_period_ms(const skc_runtime *runtime) { return runtime ? runtime->runtime.period_ms() : 0.0; }
int skc_decimation(const skc_runtime *runtime) { return runtime ? runtime->runtime.decimation() : 0; }
int skc_is_cascade(const skc_runtime *runtime) {
    return runtime && runtime->runtime.cascade() ? 1 : 0;
}
int skc_n_exits(const skc_runtime *runtime) { return runtime ? runtime->runtime.n_exits() : 0; }
double skc_exit_ms(const skc_runtime *runtime, int index) {
    return runtime ? runtime->runtime.exit_ms(index) : std::nan("");
}
int skc_realtime_safe(const skc_runtime *runtime) {
    return runtime && runtime->runtime.realtime_safe() ? 1 : 0;
}

const char *skc_reason_text(int reason) {
    switch (reason) {
        case SKC_REASON_HISTORY: return "history";
        case SKC_REASON_BAD_SAMPLE: return "bad sample in window";
        case SKC_REASON_NOT_FINITE: return "model output not finite";
        default: return "";
    }
}

}  // extern "C"
