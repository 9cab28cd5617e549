#include "cascade.hpp"

#include <cmath>
#include <limits>

#include "manifest.hpp"

namespace skcontact {

namespace {

// A number or null (null: `otherwise`).
double number_or(const json::Value &spec, const char *key, const std::string &path,
                 double otherwise) {
    const auto &value = manifest::at(spec, key, path);
    return value.is_null() ? otherwise : value.number(path + "." + key);
}

CascadeRule read_rule(const json::Value &spec, const std::string &path,
                      const std::vector<std::string> &classes) {
    namespace m = manifest;
    CascadeRule rule;
    rule.threshold = number_or(spec, "threshold", path, std::numeric_limits<double>::infinity());
    if (!(rule.threshold > 0))
        m::invalid(path + ".threshold", "a number > 0 or null (never stop early) expected");
    const auto &guard = m::at(spec, "guard_threshold", path);
    const auto &target = m::at(spec, "target_index", path);
    const auto &target_class = m::at(spec, "target_class", path);
    if (guard.is_null() != target.is_null() || guard.is_null() != target_class.is_null())
        m::invalid(path, "guard_threshold, target_index and target_class are all null (no "
                         "recall guard) or all set");
    if (guard.is_null()) return rule;
    rule.guard = guard.number(path + ".guard_threshold");
    if (!(rule.guard > 0 && rule.guard < 1))
        m::invalid(path + ".guard_threshold", "a number in (0, 1) expected");
    const long long index = target.integer(path + ".target_index");
    if (index < 0 || index >= static_cast<long long>(classes.size()))
        m::invalid(path + ".target_index",
                   "a class index in [0, " + std::to_string(classes.size()) + ") expected");
    if (classes[index] != target_class.string(path + ".target_class"))
        m::invalid(path + ".target_class", "'" + classes[index] + "' (classes[target_index]) "
                                           "expected, got '" + target_class.string(path) + "'");
    rule.target = static_cast<int>(index);
    return rule;
}

}  // namespace

int CascadeRule::decide(const double *p, int n_classes, int index, int n_exits) const noexcept {
    const int top = argmax(p, n_classes);
    if (index == n_exits - 1) return target >= 0 && p[target] >= guard ? target : top;
    if (!(p[top] >= threshold)) return -1;
    if (target >= 0 && top != target && !(p[target] < guard)) return -1;
    return top;
}

Cascade read_cascade(const json::Value &spec, const std::string &path,
                     const std::vector<std::string> &classes, const ExitContext &context) {
    namespace m = manifest;
    Cascade cascade;
    cascade.rule = read_rule(spec, path, classes);
    for (const auto &ms : m::at(spec, "exit_ms", path).array(path + ".exit_ms"))
        cascade.exit_ms.push_back(ms.number(path + ".exit_ms"));
    const auto &exits = m::at(spec, "exits", path).array(path + ".exits");
    if (exits.empty() || exits.size() != cascade.exit_ms.size())
        m::invalid(path + ".exits", "one exit per exit_ms entry (" +
                                        std::to_string(cascade.exit_ms.size()) +
                                        ", >= 1) expected, got " + std::to_string(exits.size()));
    cascade.exits.reserve(exits.size());
    for (std::size_t k = 0; k < exits.size(); ++k) {
        const std::string at = path + ".exits[" + std::to_string(k) + "]";
        const auto &spec_k = exits[k];
        if (!spec_k.is_object()) m::invalid(at, "an object expected");
        const Exit &exit = cascade.exits.emplace_back(
            m::at(spec_k, "schedule", at), m::at(spec_k, "vote", at), m::at(spec_k, "model", at),
            at, context, false);
        const double stated = m::number(spec_k, "decision_ms", at);
        const double ms = cascade.exit_ms[k];
        if (!(stated == ms))
            m::invalid(at + ".decision_ms", "equal to exit_ms[" + std::to_string(k) + "] expected");
        const double scheduled = exit.decision_ms(context.period_ms);
        if (!(std::fabs(scheduled - ms) <= 1e-9 * std::fabs(ms)))
            m::invalid(at + ".decision_ms",
                       "the schedule's last window ends at " + std::to_string(scheduled) +
                           " ms ((offset + (n_windows - 1) * step) * period_ms), the exit says " +
                           std::to_string(ms));
        if (k > 0 && !(ms > cascade.exit_ms[k - 1]))
            m::invalid(path + ".exit_ms", "strictly increasing decision times expected");
        if (exit.onset_index != cascade.exits[0].onset_index)
            m::invalid(at + ".schedule.onset_index",
                       "every exit's onset_index equal to exit 0's (" +
                           std::to_string(cascade.exits[0].onset_index) + ") expected");
    }
    return cascade;
}

}  // namespace skcontact
