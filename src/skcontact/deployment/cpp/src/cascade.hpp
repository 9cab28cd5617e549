// The exit cascade of a schema-2 bundle ("decision": "cascade"): exits at increasing
// decision times and the rule that stops at the first exit confident enough
// (docs/bundle-schema.md, "The exit cascade"; skcontact.cascade.cascade_decisions).
#pragma once

#include <string>
#include <vector>

#include "exit.hpp"
#include "json.hpp"

namespace skcontact {

// The stopping rule, in float64 on an exit's vote scores p (n_classes values):
// an early exit stops with a = argmax(p) (first maximum) when max(p) >= threshold and, with
// a guard, a == target or p[target] < guard; the last exit always decides, the target
// from p[target] >= guard on.
struct CascadeRule {
    double threshold;  // +inf: never stop early
    double guard;      // with target >= 0
    int target = -1;   // the guarded class, -1: no guard
    // The class exit `index` of `n_exits` decides, or -1 to go on to the next exit.
    int decide(const double *p, int n_classes, int index, int n_exits) const noexcept;
};

struct Cascade {
    std::vector<Exit> exits;
    std::vector<double> exit_ms;
    CascadeRule rule;
};

// The manifest's "cascade" object (path: "manifest.cascade") with the shared classes.
Cascade read_cascade(const json::Value &spec, const std::string &path,
                     const std::vector<std::string> &classes, const ExitContext &context);

}  // namespace skcontact
