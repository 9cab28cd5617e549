// skcontact.voting.SequentialVote for one contact: the vote fed one prediction at a time,
// with the early-decision rules (priority, confidence, exact early stop) in their order.
#pragma once

#include <cstdint>
#include <vector>

namespace skcontact {

// The index of the first maximum of v[0 .. n) (numpy's argmax; ties to the lowest index).
template <typename T>
int argmax(const T *v, int n) noexcept {
    int best = 0;
    for (int i = 1; i < n; ++i)
        if (v[i] > v[best]) best = i;
    return best;
}

struct VoteRules {
    bool hard = true;             // "hard": arg-max votes; "soft": mean probabilities
    int n_votes = 1;              // n_predictions
    int n_classes = 2;
    bool early_stop = false;
    bool has_confidence = false;
    double confidence = 1.0;
    int priority = -1;            // class index, -1: no priority rule
    double priority_threshold = 0.5;
    int min_predictions = 1;
};

class SequentialVote {
public:
    explicit SequentialVote(const VoteRules &rules);
    void reset() noexcept;
    // The next prediction's probabilities (n_classes values).
    void add(const float *proba) noexcept;
    int decision() const noexcept { return decision_; }  // -1 while undecided
    int n_used() const noexcept { return n_used_; }
    int n() const noexcept { return n_; }
    // MajorityVote.aggregate over the predictions used (vote fractions or mean probabilities).
    void scores(double *out) const noexcept;
    const VoteRules &rules() const noexcept { return rules_; }

private:
    void aggregate(int used, double *out) const noexcept;
    int early_choice(int n) noexcept;
    bool settled(int remaining, int *leader) const noexcept;

    VoteRules rules_;
    std::vector<double> proba_;  // (n_votes, n_classes)
    std::vector<std::int64_t> counts_;
    std::vector<double> sums_, scratch_;
    int decision_ = -1, n_used_ = 0, n_ = 0;
};

}  // namespace skcontact
