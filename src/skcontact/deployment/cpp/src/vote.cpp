#include "vote.hpp"

#include <algorithm>

namespace skcontact {

namespace {
// the exact early stop of a soft vote stops only with this much to spare (voting._SOFT_SLACK)
constexpr double kSoftSlack = 1e-9;
}  // namespace

SequentialVote::SequentialVote(const VoteRules &rules)
    : rules_(rules),
      proba_(static_cast<std::size_t>(rules.n_votes) * rules.n_classes),
      counts_(rules.n_classes),
      sums_(rules.n_classes),
      scratch_(rules.n_classes) {}

void SequentialVote::reset() noexcept {
    std::fill(counts_.begin(), counts_.end(), 0);
    std::fill(sums_.begin(), sums_.end(), 0.0);
    decision_ = -1;
    n_used_ = 0;
    n_ = 0;
}

void SequentialVote::add(const float *proba) noexcept {
    const int classes = rules_.n_classes;
    if (n_ >= rules_.n_votes) return;  // the vote is full (the stream stops at its decision)
    double *row = proba_.data() + static_cast<std::size_t>(n_) * classes;
    for (int c = 0; c < classes; ++c) row[c] = proba[c];
    counts_[argmax(row, classes)] += 1;
    for (int c = 0; c < classes; ++c) sums_[c] += row[c];
    const int n = ++n_;
    int choice = early_choice(n);
    if (n == rules_.n_votes && choice < 0) {
        aggregate(n, scratch_.data());
        choice = argmax(scratch_.data(), classes);
    }
    if (decision_ < 0 && choice >= 0) {
        decision_ = choice;
        n_used_ = n;
    }
}

void SequentialVote::aggregate(int used, double *out) const noexcept {
    const int classes = rules_.n_classes;
    if (!rules_.hard) {  // the mean of the probabilities, rows added in order
        for (int c = 0; c < classes; ++c) out[c] = 0.0;
        for (int k = 0; k < used; ++k)
            for (int c = 0; c < classes; ++c) out[c] += proba_[std::size_t(k) * classes + c];
        for (int c = 0; c < classes; ++c) out[c] /= used;
        return;
    }
    for (int c = 0; c < classes; ++c) out[c] = 0.0;
    for (int k = 0; k < used; ++k) out[argmax(proba_.data() + std::size_t(k) * classes, classes)] += 1.0;
    for (int c = 0; c < classes; ++c) out[c] /= used;
}

void SequentialVote::scores(double *out) const noexcept {
    aggregate(decision_ >= 0 ? n_used_ : n_, out);
}

int SequentialVote::early_choice(int n) noexcept {
    int choice = -1;
    const int classes = rules_.n_classes;
    if (n >= rules_.min_predictions && (rules_.priority >= 0 || rules_.has_confidence)) {
        double *posterior = scratch_.data();
        for (int c = 0; c < classes; ++c) posterior[c] = sums_[c] / n;
        if (rules_.priority >= 0 && posterior[rules_.priority] >= rules_.priority_threshold)
            choice = rules_.priority;
        if (rules_.has_confidence && choice < 0) {
            const int best = argmax(posterior, classes);
            if (posterior[best] >= rules_.confidence) choice = best;
        }
    }
    const int remaining = rules_.n_votes - n;
    int leader = -1;
    if (rules_.early_stop && remaining > 0 && choice < 0 && settled(remaining, &leader))
        choice = leader;
    return choice;
}

bool SequentialVote::settled(int remaining, int *leader) const noexcept {
    const int classes = rules_.n_classes;
    if (rules_.hard) {
        const int top = argmax(counts_.data(), classes);
        *leader = top;
        for (int j = 0; j < classes; ++j) {
            if (j == top) continue;
            // a rival taking every remaining vote still loses: by a vote if it comes before
            // the leader (ties go to the lower index), by a tie if it comes after
            const std::int64_t need = remaining + (j < top ? 1 : 0);
            if (counts_[top] - counts_[j] < need) return false;
        }
        return true;
    }
    const int top = argmax(sums_.data(), classes);
    *leader = top;
    for (int j = 0; j < classes; ++j)
        if (j != top && !(sums_[top] - sums_[j] > remaining + kSoftSlack)) return false;
    return true;
}

}  // namespace skcontact
