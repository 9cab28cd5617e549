// The exit cascade's stopping rule (CascadeRule::decide) on hand-made vote scores: early
// stops at the threshold, the guard holding back a non-target class, the last exit always
// deciding (the target from the guard threshold on), ties to the lowest class index.
#include <cstdio>
#include <limits>

#include "cascade.hpp"

namespace {

int failures = 0;

void expect(int got, int want, const char *what) {
    if (got != want) {
        std::fprintf(stderr, "FAILED: %s: got %d, expected %d\n", what, got, want);
        ++failures;
    }
}

}  // namespace

int main() {
    using skcontact::CascadeRule;
    const double clear[3] = {0.2, 0.1, 0.7}, unsure[3] = {0.3, 0.3, 0.4};
    const double tie[3] = {0.45, 0.45, 0.1}, humanish[3] = {0.05, 0.25, 0.7};
    const double human[3] = {0.1, 0.8, 0.1};

    CascadeRule plain{0.7, 0.0, -1};
    expect(plain.decide(clear, 3, 0, 3), 2, "top probability at the threshold stops");
    expect(plain.decide(unsure, 3, 1, 3), -1, "below the threshold goes on");
    expect(plain.decide(unsure, 3, 2, 3), 2, "the last exit always decides");
    expect(plain.decide(tie, 3, 2, 3), 0, "ties go to the lowest class index");

    CascadeRule never{std::numeric_limits<double>::infinity(), 0.0, -1};
    expect(never.decide(human, 3, 0, 2), -1, "an infinite threshold never stops early");
    expect(never.decide(human, 3, 1, 2), 1, "... and the last exit decides");

    CascadeRule guarded{0.7, 0.2, 1};  // guard the class at index 1 at 0.2
    expect(guarded.decide(clear, 3, 0, 3), 2, "the target's probability below the guard: stop");
    expect(guarded.decide(humanish, 3, 0, 3), -1, "the target's probability at 0.25: wait");
    expect(guarded.decide(human, 3, 1, 3), 1, "the target itself stops early");
    expect(guarded.decide(humanish, 3, 2, 3), 1, "the last exit calls the target from 0.2 on");
    expect(guarded.decide(clear, 3, 2, 3), 2, "... and the arg-max below it");
    const double at_guard[3] = {0.1, 0.2, 0.7};
    expect(guarded.decide(at_guard, 3, 0, 3), -1, "exactly at the guard threshold: wait");
    expect(guarded.decide(at_guard, 3, 2, 3), 1, "... and the last exit calls the target");

    if (failures) return 1;
    std::printf("ok\n");
    return 0;
}
