// The stream state machine of skcontact.deployment.StreamingClassifier, on a bundle: one
// sample buffer on the model's grid, the onset rule, bad samples, and the exits' windows.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "cascade.hpp"
#include "exit.hpp"
#include "json.hpp"
#include "manifest.hpp"
#include "skcontact/runtime.hpp"

namespace skcontact {

namespace {

constexpr const char *kSignals[SKC_N_JOINTS] = {"tau_J", "tau_J_d", "q", "q_d",
                                                "dq", "dq_d", "tau_ext"};
// schema 1: one classifier; schema 2 adds "decision" ("vote" as 1, or "cascade")
constexpr long long kOldestSchema = 1, kNewestSchema = 2;

// bad-sample reasons, in skc_status.bad_samples order
enum Reason { kNone = -1, kShape = 0, kNan = 1, kTime = 2, kGap = 3 };
constexpr unsigned kBits[4] = {SKC_FLAG_SHAPE, SKC_FLAG_NAN, SKC_FLAG_TIME, SKC_FLAG_GAP};

enum State { kWaiting = 0, kClassifying = 1, kDecided = 2 };

using Clock = std::chrono::steady_clock;

std::string read_file(const std::string &path, bool binary) {
    std::ifstream file(path, binary ? std::ios::binary : std::ios::in);
    if (!file) throw BundleError("cannot read " + path);
    return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

bool file_exists(const std::string &path) { return static_cast<bool>(std::ifstream(path)); }

using manifest::invalid;

int signal_index(const std::string &name, const std::string &path) {
    for (int i = 0; i < SKC_N_JOINTS; ++i)
        if (name == kSignals[i]) return i;
    invalid(path, "unknown signal '" + name +
                      "' (tau_J, tau_J_d, q, q_d, dq, dq_d or tau_ext expected)");
}

double elapsed_ms(Clock::time_point started) noexcept {
    return std::chrono::duration<double, std::milli>(Clock::now() - started).count();
}

}  // namespace

Policy parse_policy(const std::string &name) {
    if (name == "skip") return Policy::Skip;
    if (name == "hold") return Policy::Hold;
    if (name == "abstain") return Policy::Abstain;
    throw BundleError("the bad-sample policy must be 'skip', 'hold' or 'abstain', got '" + name +
                      "'");
}

const char *policy_name(Policy policy) noexcept {
    switch (policy) {
        case Policy::Skip: return "skip";
        case Policy::Hold: return "hold";
        case Policy::Abstain: return "abstain";
    }
    return "?";
}

struct Runtime::Impl {
    // -- what the bundle says ------------------------------------------------------------
    std::vector<std::string> classes;
    int n_channels = 0, decimation = 1;
    double period_ms = 5.0;
    struct Channel {
        int plus, minus, joint;  // signal indices (minus -1: none), joint 0-6
    };
    std::vector<Channel> definition;
    Policy policy = Policy::Hold;
    double time_tolerance = 0.5;
    std::int64_t stuck_after = -1;
    // the decision: one exit whose vote decides ("vote"), or a cascade's exits and rule
    std::vector<Exit> exits;
    std::vector<double> exit_ms;
    bool is_cascade = false;
    CascadeRule rule{};
    bool realtime_safe = true;

    // -- buffers (allocated once) -----------------------------------------------------------
    int capacity = 0;
    std::int64_t max_fill = 0;
    std::vector<float> ring;
    std::vector<double> row, last_good, held, scores;

    // -- state ------------------------------------------------------------------------------
    std::int64_t clock = 0;
    int write = 0;
    int state = kWaiting;
    bool has_last_time = false;
    double last_time = 0.0, last_stamp = 0.0;
    std::int64_t last_bad = -1;
    int last_bad_reason = kNone;
    bool last_contact = false;
    std::int64_t counts[4] = {0, 0, 0, 0};
    std::int64_t contact_run = 0, stuck = 0;
    unsigned last_flag = 0;
    double last_compute_ms = 0.0, max_ms = 0.0;
    std::int64_t onset = 0;
    int current = 0;  // the exit the decision waits for
    unsigned flags = 0;

    Impl(const std::string &dir, const Options &options);
    void load(const std::string &dir, const Options &options);
    void load_decision(const json::Value &root, long long version, const ExitContext &context);
    void reset() noexcept;
    bool step(int reason, bool contact, std::optional<double> time, Decision *out) noexcept;
    int check_time(double time, int reason, std::int64_t *gap) noexcept;
    void note_bad(int reason, std::int64_t position) noexcept;
    bool fill(std::int64_t missing, Decision *out) noexcept;
    bool advance(bool contact, bool rearm, Decision *out) noexcept;
    void start(std::int64_t position) noexcept;
    void predict(Exit &exit) noexcept;
    bool resolve(Clock::time_point started, Decision *out) noexcept;
    double account(Clock::time_point started) noexcept;
    void finish(Clock::time_point started, int abstain, int label, Decision *out) noexcept;
};

Runtime::Impl::Impl(const std::string &dir, const Options &options) {
    try {
        load(dir, options);
    } catch (const json::Error &error) {  // a field missing or of the wrong type
        throw BundleError(dir + "/manifest.json: " + error.message);
    }
}

void Runtime::Impl::load(const std::string &dir, const Options &options) {
    namespace m = manifest;
    const std::string manifest_path = dir + "/manifest.json";
    if (!file_exists(manifest_path))
        throw BundleError("cannot read " + manifest_path + ": a bundle is the folder "
                          "skcontact.deployment.export_bundle writes (it holds manifest.json)");
    json::Value root;
    try {
        root = json::Value::parse(read_file(manifest_path, false));
    } catch (const json::Error &error) {
        throw BundleError(manifest_path + ": " + error.message);
    }
    if (!root.is_object()) invalid("manifest", "an object expected");
    if (m::string(root, "schema", "manifest") != "skcontact-bundle")
        invalid("manifest.schema", "'skcontact-bundle' expected");
    const long long version = m::integer(root, "schema_version", "manifest");
    if (version < kOldestSchema || version > kNewestSchema)
        invalid("manifest.schema_version", "this runtime reads schema versions " +
                                               std::to_string(kOldestSchema) + " to " +
                                               std::to_string(kNewestSchema) + ", the bundle has " +
                                               std::to_string(version));

    for (const auto &name : m::at(root, "classes", "manifest").array("manifest.classes"))
        classes.push_back(name.string("manifest.classes"));
    if (classes.size() < 2 || classes.size() > SKC_MAX_CLASSES)
        invalid("manifest.classes", "2 to " + std::to_string(SKC_MAX_CLASSES) + " classes expected, got " +
                                        std::to_string(classes.size()));
    const int n_classes = static_cast<int>(classes.size());

    const auto &channels = m::at(root, "channels", "manifest");
    n_channels = m::small_integer(channels, "n_channels", "manifest.channels");
    const auto &entries =
        m::at(channels, "definition", "manifest.channels").array("manifest.channels.definition");
    if (n_channels < 1 || entries.size() != std::size_t(n_channels))
        invalid("manifest.channels.definition", "one entry per channel (" + std::to_string(n_channels) +
                                                    ") expected, got " + std::to_string(entries.size()));
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const std::string path = "manifest.channels.definition[" + std::to_string(i) + "]";
        Channel channel{};
        channel.plus = signal_index(m::string(entries[i], "plus", path), path + ".plus");
        const auto &minus = m::at(entries[i], "minus", path);
        channel.minus = minus.is_null() ? -1
                                        : signal_index(minus.string(path + ".minus"),
                                                       path + ".minus");
        const long long joint = m::integer(entries[i], "joint", path);
        if (joint < 1 || joint > SKC_N_JOINTS) invalid(path + ".joint", "a joint 1-7 expected");
        channel.joint = static_cast<int>(joint - 1);
        definition.push_back(channel);
    }

    const auto &sampling = m::at(root, "sampling", "manifest");
    period_ms = m::number(sampling, "period_ms", "manifest.sampling");
    if (!(period_ms > 0) || !std::isfinite(period_ms)) invalid("manifest.sampling.period_ms", "> 0 expected");
    decimation = m::small_integer(sampling, "decimation", "manifest.sampling");
    if (decimation < 1) invalid("manifest.sampling.decimation", ">= 1 expected");

    const auto &onset_rule = m::at(root, "onset", "manifest");
    if (m::string(onset_rule, "rule", "manifest.onset") != "flag")
        invalid("manifest.onset.rule", "this runtime knows the onset rule 'flag' only");
    if (m::string(onset_rule, "rearm", "manifest.onset") != "flag_off")
        invalid("manifest.onset.rearm", "this runtime knows the re-arming 'flag_off' only");

    const auto &bad = m::at(root, "bad_samples", "manifest");
    policy = options.policy ? *options.policy : parse_policy(m::string(bad, "policy", "manifest.bad_samples"));
    time_tolerance = m::number(bad, "time_tolerance", "manifest.bad_samples");
    if (!(time_tolerance >= 0 && time_tolerance < 1))
        invalid("manifest.bad_samples.time_tolerance", "a number in [0, 1) expected");
    const auto &max_contact = m::at(bad, "max_contact_ms", "manifest.bad_samples");
    if (!max_contact.is_null()) {
        const double ms = max_contact.number("manifest.bad_samples.max_contact_ms");
        if (!(ms > 0)) invalid("manifest.bad_samples.max_contact_ms", "> 0 or null expected");
        stuck_after = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(ms / period_ms)));
    }

    const std::string weights_path = dir + "/weights.bin";
    std::vector<unsigned char> weights;
    if (file_exists(weights_path)) {
        const std::string bytes = read_file(weights_path, true);
        weights.assign(bytes.begin(), bytes.end());
    }
    load_decision(root, version, {n_channels, n_classes, period_ms, weights, dir, options.torch_threads});

    // one buffer for every exit: the longest history any window needs
    capacity = 0;
    std::int64_t span = 0;
    for (const Exit &exit : exits) {
        capacity = std::max(capacity, exit.history());
        span = std::max(span, exit.span());
        realtime_safe = realtime_safe && exit.realtime_safe();
    }
    ring.assign(static_cast<std::size_t>(2 * capacity) * n_channels, 0.0f);
    row.assign(n_channels, 0.0);
    last_good.assign(n_channels, 0.0);
    held.assign(n_channels, 0.0);
    scores.assign(n_classes, 0.0);
    // most samples a gap is filled with: enough to finish a contact and refill the ring
    max_fill = capacity + span + 1;
    reset();
}

// "decision": "vote" (schema 1's only kind) reads schedule, vote and model; "cascade" the
// cascade object (and the other three must be null).
void Runtime::Impl::load_decision(const json::Value &root, long long version,
                                  const ExitContext &context) {
    namespace m = manifest;
    const std::string kind = version >= 2 ? m::string(root, "decision", "manifest") : "vote";
    if (kind == "vote") {
        exits.emplace_back(m::at(root, "schedule", "manifest"), m::at(root, "vote", "manifest"),
                           m::at(root, "model", "manifest"), "manifest", context, true);
        exit_ms.push_back(exits[0].decision_ms(period_ms));
        return;
    }
    if (kind != "cascade") invalid("manifest.decision", "'vote' or 'cascade' expected, got '" + kind + "'");
    for (const char *key : {"schedule", "vote", "guarantee", "model"})
        if (!m::at(root, key, "manifest").is_null())
            invalid(std::string("manifest.") + key, "null expected in a cascade bundle (each exit "
                                                    "has its own, under cascade.exits)");
    Cascade cascade = read_cascade(m::at(root, "cascade", "manifest"), "manifest.cascade", classes,
                                   context);
    exits = std::move(cascade.exits);
    exit_ms = std::move(cascade.exit_ms);
    rule = cascade.rule;
    is_cascade = true;
}

void Runtime::Impl::reset() noexcept {
    std::fill(ring.begin(), ring.end(), 0.0f);
    std::fill(last_good.begin(), last_good.end(), 0.0);
    clock = 0;
    write = 0;
    state = kWaiting;
    has_last_time = false;
    last_stamp = std::numeric_limits<double>::quiet_NaN();
    last_bad = -1;
    last_bad_reason = kNone;
    last_contact = false;
    std::fill(std::begin(counts), std::end(counts), 0);
    contact_run = 0;
    stuck = 0;
    last_flag = 0;
    last_compute_ms = 0.0;
    current = 0;
    for (Exit &exit : exits) exit.vote.reset();
}

// StreamingClassifier._check_time: the reason after checking the stamp; *gap missing samples
int Runtime::Impl::check_time(double time, int reason, std::int64_t *gap) noexcept {
    *gap = 0;
    if (!has_last_time) {
        if (!std::isfinite(time)) return reason != kNone ? reason : kTime;
        has_last_time = true;
        last_time = last_stamp = time;
        return reason;
    }
    const double last = last_time;
    const double steps = (time - last) * 1000.0 / period_ms;
    if (!(steps >= 1.0 - time_tolerance)) {  // also NaN: a missing or bad stamp
        const double previous = last_stamp;
        if (std::isfinite(time)) last_stamp = time;
        if (std::fabs((time - previous) * 1000.0 / period_ms - 1.0) <= time_tolerance) {
            // one period after the previous (flagged) stamp: on time, the new time base
            last_time = time;
            return reason;
        }
        if (policy != Policy::Skip) last_time = last + period_ms / 1000.0;
        return reason != kNone ? reason : kTime;
    }
    last_time = last_stamp = time;
    if (steps > 1.0 + time_tolerance) {
        if (!std::isfinite(steps)) {
            *gap = 1;
        } else {
            // Python's round: half to even (the default rounding mode); a huge gap is capped
            const double rounded = std::nearbyint(std::min(steps, 4.0e18));
            *gap = std::max<std::int64_t>(static_cast<std::int64_t>(rounded) - 1, 1);
        }
    }
    return reason;
}

void Runtime::Impl::note_bad(int reason, std::int64_t position) noexcept {
    last_bad = position;
    last_bad_reason = reason;
    if (state == kClassifying) flags |= kBits[reason];
}

bool Runtime::Impl::step(int reason, bool contact, std::optional<double> time,
                         Decision *out) noexcept {
    std::int64_t gap = 0;
    if (time) reason = check_time(*time, reason, &gap);
    last_flag = reason != kNone ? kBits[reason] : gap ? SKC_FLAG_GAP : 0u;
    if (reason != kNone) counts[reason] += 1;
    if (gap) counts[kGap] += 1;
    if (contact) {
        contact_run += 1;
        if (contact_run == stuck_after) stuck += 1;
    } else {
        contact_run = 0;
    }
    if (reason != kNone) {
        if (policy == Policy::Skip) {
            note_bad(reason, clock);
            return false;
        }
        std::copy(last_good.begin(), last_good.end(), row.begin());
    }
    Decision filled;
    bool from_fill = false;
    if (gap && policy != Policy::Skip) from_fill = fill(gap, &filled);
    else if (gap) note_bad(kGap, clock);
    if (reason != kNone) note_bad(reason, clock);
    else std::copy(row.begin(), row.end(), last_good.begin());
    Decision now;
    if (advance(contact, true, &now)) {
        if (out) *out = now;
        return true;
    }
    if (from_fill && out) *out = filled;
    return from_fill;
}

bool Runtime::Impl::fill(std::int64_t missing, Decision *out) noexcept {
    bool decided = false;
    const std::int64_t count = std::min(missing, max_fill);
    std::copy(row.begin(), row.end(), held.begin());
    std::copy(last_good.begin(), last_good.end(), row.begin());
    Decision decision;
    for (std::int64_t i = 0; i < count; ++i) {
        note_bad(kGap, clock);
        if (advance(last_contact, false, &decision)) {
            *out = decision;
            decided = true;
        }
    }
    clock += missing - count;
    write = static_cast<int>(clock % capacity);
    std::copy(held.begin(), held.end(), row.begin());
    return decided;
}


bool Runtime::Impl::advance(bool contact, bool rearm, Decision *out) noexcept {
    const int w = write;
    float *slot = ring.data() + std::size_t(w) * n_channels;
    float *twin = ring.data() + std::size_t(w + capacity) * n_channels;
    for (int c = 0; c < n_channels; ++c) slot[c] = twin[c] = static_cast<float>(row[c]);
    const std::int64_t position = clock;
    clock += 1;
    write = w + 1 < capacity ? w + 1 : 0;
    last_contact = contact;
    if (state == kDecided) {
        if (rearm && !contact) state = kWaiting;
        return false;
    }
    if (state == kWaiting) {
        if (!contact) return false;
        start(position);
    }
    // every exit's windows that end here, then the decision from the exit it waits for on
    const auto started = Clock::now();
    bool predicted = false;
    for (std::size_t k = current; k < exits.size(); ++k) {
        Exit &exit = exits[k];
        while (!exit.complete() && exit.next_end <= clock) {
            if (exit.mark != SKC_REASON_NONE) {
                exit.advance_window();  // its later windows are not predicted
                continue;
            }
            predict(exit);
            predicted = true;
        }
    }
    if (resolve(started, out)) return true;
    if (predicted) account(started);
    return false;
}

void Runtime::Impl::start(std::int64_t position) noexcept {
    state = kClassifying;
    onset = position;
    current = 0;
    max_ms = 0.0;
    flags = 0;
    std::int64_t reach = std::numeric_limits<std::int64_t>::max();  // the earliest window start
    for (Exit &exit : exits) {
        exit.start(position);
        reach = std::min(reach, exit.next_end - exit.length);
    }
    if (last_bad_reason != kNone && last_bad >= reach) flags |= kBits[last_bad_reason];
}

// The exit's window ending at next_end: refused (the exit marked) when it reaches before
// the first sample or, under "abstain", holds a replaced or filled sample; else predicted
// (marked when its output is not finite).
void Runtime::Impl::predict(Exit &exit) noexcept {
    const std::int64_t end = exit.next_end;
    exit.advance_window();
    if (end - exit.length < 0) {
        exit.mark = SKC_REASON_HISTORY;
        return;
    }
    if (policy == Policy::Abstain && last_bad >= end - exit.length) {
        exit.mark = SKC_REASON_BAD_SAMPLE;
        return;
    }
    // the newest sample sits at write - 1 + capacity in the doubled ring
    const std::int64_t stop = write + capacity - (clock - end);
    if (!exit.predict(ring.data() + std::size_t(stop - exit.length) * n_channels))
        exit.mark = SKC_REASON_NOT_FINITE;
}

// The exits in order from the one the decision waits for. One classifier's vote: a
// marked window abstains at once, its vote's decision decides. A cascade: an exit is
// evaluated when its last window is reached: marked, it abstains; else the rule decides
// or goes on to the next exit (a later exit's windows never matter to a contact an
// earlier one decides).
bool Runtime::Impl::resolve(Clock::time_point started, Decision *out) noexcept {
    const int n_exits = static_cast<int>(exits.size());
    while (current < n_exits) {
        const Exit &exit = exits[current];
        if (!is_cascade && exit.mark != SKC_REASON_NONE) {
            finish(started, exit.mark, -1, out);
            return true;
        }
        if (!exit.complete()) return false;
        if (exit.mark != SKC_REASON_NONE) {
            finish(started, exit.mark, -1, out);
            return true;
        }
        int label = exit.vote.decision();
        if (is_cascade) {
            exit.vote.scores(scores.data());
            label = rule.decide(scores.data(), static_cast<int>(classes.size()), current, n_exits);
        }
        if (label >= 0) {
            finish(started, SKC_REASON_NONE, label, out);
            return true;
        }
        current += 1;
    }
    return false;  // not reached: the last exit always decides
}

double Runtime::Impl::account(Clock::time_point started) noexcept {
    const double elapsed = elapsed_ms(started);
    last_compute_ms = elapsed;
    if (elapsed > max_ms) max_ms = elapsed;
    return elapsed;
}

void Runtime::Impl::finish(Clock::time_point started, int abstain, int label,
                           Decision *out) noexcept {
    state = kDecided;
    const Exit &exit = exits[current];
    Decision d;
    std::memset(&d, 0, sizeof d);
    d.n_classes = static_cast<int>(classes.size());
    if (abstain == SKC_REASON_NONE) {
        d.class_index = label;
        exit.vote.scores(d.proba);
        d.n_predictions = exit.vote.n_used();
        d.exit_index = current;
    } else {
        d.class_index = -1;
        d.n_predictions = exit.vote.n();
        d.exit_index = -1;
    }
    const double compute = account(started);
    const std::int64_t decided = clock - 1;
    d.latency_ms = double(decided + 1 - onset) * period_ms + compute;
    d.compute_ms = compute;
    d.max_compute_ms = max_ms;
    d.onset_sample = onset;
    d.decided_sample = decided;
    d.flags = flags;
    d.reason = abstain;
    if (out) *out = d;
}

Runtime::Runtime(const std::string &bundle_dir, const Options &options)
    : impl_(std::make_unique<Impl>(bundle_dir, options)) {}

Runtime::~Runtime() = default;

bool Runtime::update(const double *channels, std::size_t n_values, bool contact,
                     std::optional<double> time, Decision *out) noexcept {
    Impl &s = *impl_;
    int reason = kNone;
    if (channels == nullptr || n_values != std::size_t(s.n_channels)) {
        reason = kShape;
    } else {
        bool finite = true;
        for (int c = 0; c < s.n_channels; ++c) {
            s.row[c] = channels[c];
            finite = finite && std::isfinite(channels[c]);
        }
        if (!finite) reason = kNan;
    }
    return s.step(reason, contact, time, out);
}

bool Runtime::update(const RobotState &state, bool contact, std::optional<double> time,
                     Decision *out) noexcept {
    Impl &s = *impl_;
    const double *fields[SKC_N_JOINTS] = {state.tau_J, state.tau_J_d, state.q, state.q_d,
                                          state.dq, state.dq_d, state.tau_ext};
    int reason = kNone;
    bool finite = true;
    for (int c = 0; c < s.n_channels && reason == kNone; ++c) {
        const Impl::Channel &channel = s.definition[c];
        const double *plus = fields[channel.plus];
        const double *minus = channel.minus >= 0 ? fields[channel.minus] : nullptr;
        if (plus == nullptr || (channel.minus >= 0 && minus == nullptr)) {
            reason = kShape;
            break;
        }
        const double value = minus ? plus[channel.joint] - minus[channel.joint] : plus[channel.joint];
        s.row[c] = value;
        finite = finite && std::isfinite(value);
    }
    if (reason == kNone && !finite) reason = kNan;
    return s.step(reason, contact, time, out);
}

void Runtime::reset() noexcept { impl_->reset(); }

Status Runtime::status() const noexcept {
    const Impl &s = *impl_;
    Status status{};
    status.state = s.state;
    status.n_samples = s.clock;
    for (const Exit &exit : s.exits) status.predictions += exit.vote.n();
    status.last_flag = s.last_flag;
    for (int i = 0; i < 4; ++i) status.bad_samples[i] = s.counts[i];
    status.contact_stuck = s.stuck_after > 0 && s.contact_run >= s.stuck_after;
    status.stuck_contacts = s.stuck;
    return status;
}

const std::vector<std::string> &Runtime::classes() const noexcept { return impl_->classes; }
int Runtime::n_channels() const noexcept { return impl_->n_channels; }
int Runtime::window_length() const noexcept {
    int longest = 0;
    for (const Exit &exit : impl_->exits) longest = std::max(longest, exit.length);
    return longest;
}
double Runtime::period_ms() const noexcept { return impl_->period_ms; }
int Runtime::decimation() const noexcept { return impl_->decimation; }
bool Runtime::realtime_safe() const noexcept { return impl_->realtime_safe; }
Policy Runtime::policy() const noexcept { return impl_->policy; }
bool Runtime::cascade() const noexcept { return impl_->is_cascade; }
int Runtime::n_exits() const noexcept { return static_cast<int>(impl_->exits.size()); }
double Runtime::exit_ms(int index) const noexcept {
    const auto &times = impl_->exit_ms;
    return index >= 0 && std::size_t(index) < times.size() ? times[index]
                                                           : std::numeric_limits<double>::quiet_NaN();
}

RobotStateDecimator::RobotStateDecimator(Runtime &runtime) noexcept
    : runtime_(runtime), decimation_(runtime.decimation()) {}

bool RobotStateDecimator::tick(const RobotState &state, bool contact, std::optional<double> time,
                               Decision *out) noexcept {
    const bool kept = ticks_ % decimation_ == 0;
    ticks_ += 1;
    return kept && runtime_.update(state, contact, time, out);
}

void RobotStateDecimator::reset() noexcept { ticks_ = 0; }

}  // namespace skcontact
