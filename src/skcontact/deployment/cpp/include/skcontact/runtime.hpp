// skcontact C++ runtime: the contact classifier of a deployment bundle, one sample at a time,
// deciding as skcontact.deployment.StreamingClassifier does.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "skcontact/skcontact.h"

namespace skcontact {

using Decision = skc_decision;
using RobotState = skc_robot_state;
using Status = skc_status;

// What a bad sample (wrong shape, non-finite value, bad time stamp) or a gap does.
enum class Policy { Skip, Hold, Abstain };

// A bundle that cannot be loaded: the message names the file, the field and what was expected.
class BundleError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// "skip" / "hold" / "abstain" (BundleError otherwise).
Policy parse_policy(const std::string &name);
const char *policy_name(Policy policy) noexcept;

struct Options {
    std::optional<Policy> policy;  // empty: the bundle's bad_samples.policy
    int torch_threads = 1;         // intra-op threads of a TorchScript node
};

// The classifier of one bundle: one classifier's vote ("decision": "vote", every schema-1
// bundle) or an exit cascade ("decision": "cascade": exits at increasing decision times,
// the first whose rule says stop decides; Decision::exit_index says which).
// Construction reads the bundle and allocates every buffer;
// update / reset / status then allocate nothing, lock nothing and never throw (a native
// model; a TorchScript node runs libtorch, which allocates). Not thread-safe: one thread
// calls update.
class Runtime {
public:
    explicit Runtime(const std::string &bundle_dir, const Options &options = {});
    ~Runtime();
    Runtime(const Runtime &) = delete;
    Runtime &operator=(const Runtime &) = delete;

    // One sample at the model's rate: the model's channels (n_values of them), the contact
    // flag, the time stamp in seconds (empty: no time checks). True when this sample
    // brought a decision (written to *out when out is not null).
    bool update(const double *channels, std::size_t n_values, bool contact,
                std::optional<double> time, Decision *out) noexcept;
    // The channels computed from the robot state as the bundle's channels.definition says.
    bool update(const RobotState &state, bool contact, std::optional<double> time,
                Decision *out) noexcept;
    // Forget the history, any contact in progress and the bad-sample counters.
    void reset() noexcept;
    Status status() const noexcept;

    const std::vector<std::string> &classes() const noexcept;
    int n_channels() const noexcept;
    int window_length() const noexcept;  // the longest window of the exits
    double period_ms() const noexcept;
    int decimation() const noexcept;  // robot states per model sample
    bool realtime_safe() const noexcept;
    Policy policy() const noexcept;
    bool cascade() const noexcept;        // an exit cascade (else one classifier's vote)
    int n_exits() const noexcept;         // 1 for one classifier
    // Exit index's decision time after the onset in ms; NaN out of range. A cascade's
    // decision at exit k has latency_ms >= exit_ms(k); a vote bundle's exit 0 is its full
    // vote's time (its early rules may decide sooner).
    double exit_ms(int index) const noexcept;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Brings a robot state stream (1 kHz) to the model's rate: every decimation-th tick, the
// first one kept, goes to Runtime::update; the contact flag and time are the kept tick's.
class RobotStateDecimator {
public:
    explicit RobotStateDecimator(Runtime &runtime) noexcept;
    // False at once on a dropped tick; otherwise Runtime::update's result.
    bool tick(const RobotState &state, bool contact, std::optional<double> time,
              Decision *out) noexcept;
    void reset() noexcept;  // the next tick is kept (call with Runtime::reset)

private:
    Runtime &runtime_;
    std::int64_t decimation_;
    std::int64_t ticks_ = 0;
};

}  // namespace skcontact
