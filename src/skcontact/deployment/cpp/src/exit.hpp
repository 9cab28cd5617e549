// One exit of a bundle's decision: a window schedule, a vote and a window model. A
// one-classifier ("vote") bundle has one exit, whose vote may decide early by its rules; a
// cascade bundle has one per decision time, with plain votes (cascade.hpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "json.hpp"
#include "model.hpp"
#include "vote.hpp"

namespace skcontact {

// What the exit's manifest objects are read with.
struct ExitContext {
    int n_channels, n_classes;
    double period_ms;
    const std::vector<unsigned char> &weights;  // weights.bin, shared by the exits
    const std::string &bundle_dir;
    int torch_threads;
};

class Exit {
public:
    // Reads `schedule`, `vote` and `model` (their paths in errors: path + ".schedule", ...).
    // early_rules: whether the vote may carry priority / confidence / early-stop rules.
    Exit(const json::Value &schedule, const json::Value &vote, const json::Value &model,
         const std::string &path, const ExitContext &context, bool early_rules);

    // -- what the bundle says -----------------------------------------------------------
    int length = 0, offset = 0, step = 1, n_windows = 1, onset_index = 0;
    bool realtime_safe() const { return model_->realtime_safe(); }
    // The time of its last window's end after the onset (ms): where a full vote decides.
    double decision_ms(double period_ms) const {
        return double(offset + std::int64_t(n_windows - 1) * step) * period_ms;
    }
    // Samples of history a window needs when it is predicted on (its length, plus those
    // arrived since its end: 1 at the onset for offset 0, more for negative offsets).
    int history() const { return length + (offset < 1 ? 1 - offset : 0); }
    // Samples from the onset to the end of the last window (0 if it ends before).
    std::int64_t span() const {
        return (offset > 0 ? offset : 0) + std::int64_t(n_windows - 1) * step;
    }

    // -- one contact --------------------------------------------------------------------
    void start(std::int64_t onset) noexcept;
    // Its vote decided (early rules, or its last window), or every window was reached
    // (a marked exit's later windows are reached without being predicted).
    bool complete() const noexcept { return vote.decision() >= 0 || n_seen == n_windows; }
    // The window ending at next_end, `first` its oldest sample (n_channels floats per
    // sample, samples in time order): model and vote. False when the output is not finite.
    bool predict(const float *first) noexcept;
    // The window that ends at next_end is reached (predicted, refused or, once the exit
    // is marked, passed over).
    void advance_window() noexcept {
        next_end += step;
        n_seen += 1;
    }

    SequentialVote vote;
    std::int64_t next_end = 0;
    int n_seen = 0;  // windows of the contact reached
    int mark = 0;    // SKC_REASON_* of the window that could not be predicted (0: none)

private:
    int n_channels_;
    std::unique_ptr<Node> model_;
    std::vector<float> input_, output_;
};

}  // namespace skcontact
