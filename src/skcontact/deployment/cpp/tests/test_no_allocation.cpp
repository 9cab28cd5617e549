// After construction, Runtime::update allocates nothing and takes no lock: the global
// operator new / delete, malloc / calloc / realloc / free and pthread_mutex_lock of this
// executable count their calls while the test streams samples (good ones, NaN, repeated and
// skipped time stamps, gaps, missing fields) through a bundle under every bad-sample policy;
// the counts must stay 0. A decision's exit must be one of the bundle's (a cascade's no
// earlier than that exit's time); an exit cascade bundle must decide at more than one exit.
#include <dlfcn.h>
#include <pthread.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <optional>
#include <vector>

#include "skcontact/runtime.hpp"

namespace {
bool counting = false;
long news = 0, mallocs = 0, locks = 0;
using MutexLock = int (*)(pthread_mutex_t *);
MutexLock real_mutex_lock = nullptr;  // found on first use (libraries lock before main)
}  // namespace

extern "C" {
void *__libc_malloc(std::size_t);
void *__libc_calloc(std::size_t, std::size_t);
void *__libc_realloc(void *, std::size_t);
void __libc_free(void *);

void *malloc(std::size_t n) {
    if (counting) ++mallocs;
    return __libc_malloc(n);
}
void *calloc(std::size_t n, std::size_t size) {
    if (counting) ++mallocs;
    return __libc_calloc(n, size);
}
void *realloc(void *p, std::size_t n) {
    if (counting) ++mallocs;
    return __libc_realloc(p, n);
}
void free(void *p) {
    if (counting && p) ++mallocs;
    __libc_free(p);
}

int pthread_mutex_lock(pthread_mutex_t *mutex) {
    if (counting) ++locks;
    if (real_mutex_lock == nullptr)
        real_mutex_lock = reinterpret_cast<MutexLock>(dlsym(RTLD_NEXT, "pthread_mutex_lock"));
    return real_mutex_lock(mutex);
}
}

void *operator new(std::size_t n) {
    if (counting) ++news;
    if (void *p = __libc_malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void *operator new[](std::size_t n) { return operator new(n); }
void *operator new(std::size_t n, const std::nothrow_t &) noexcept {
    if (counting) ++news;
    return __libc_malloc(n ? n : 1);
}
void *operator new[](std::size_t n, const std::nothrow_t &t) noexcept { return operator new(n, t); }
void operator delete(void *p) noexcept {
    if (counting && p) ++news;
    __libc_free(p);
}
void operator delete[](void *p) noexcept { operator delete(p); }
void operator delete(void *p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void *p, std::size_t) noexcept { operator delete(p); }

namespace {

int failures = 0;

void expect(bool ok, const char *what) {
    if (!ok) {
        std::fprintf(stderr, "FAILED: %s\n", what);
        ++failures;
    }
}

// Decisions per exit (a cascade has at most this many exits here).
constexpr int kMaxExits = 16;
long per_exit[kMaxExits];
long bad_exits = 0;

// A stream of n samples at the bundle's rate: contacts of 60 samples every 150, bad samples
// and time faults sprinkled in. Returns the decisions seen.
long stream(skcontact::Runtime &runtime, int n, bool raw) {
    const int channels = runtime.n_channels();
    const double period = runtime.period_ms() / 1000.0;
    std::vector<double> row(channels), joints[7];
    for (auto &j : joints) j.assign(7, 0.0);
    long decisions = 0;
    double time = 0.0;
    skcontact::Decision decision;
    runtime.reset();
    counting = true;
    for (int i = 0; i < n; ++i) {
        const bool contact = i % 150 >= 70 && i % 150 < 130;
        for (int c = 0; c < channels; ++c)
            row[c] = std::sin(0.05 * i + c) + (contact ? 0.5 * c : 0.0);
        for (int s = 0; s < 7; ++s)
            for (int j = 0; j < 7; ++j) joints[s][j] = std::cos(0.03 * i + s + j) * (contact ? 2 : 1);
        if (i % 97 == 13) row[i % channels] = std::nan("");
        if (i % 89 == 5) joints[2][3] = HUGE_VAL;
        time += i % 113 == 7 ? 0.0 : (i % 131 == 9 ? 40 * period : period);  // repeat / gap
        if (i % 151 == 3) time += 1e6 * period;                                // a huge gap
        std::optional<double> stamp = time;
        if (i % 211 == 11) stamp = std::nan("");
        bool decided;
        if (raw) {
            skcontact::RobotState state{joints[0].data(), joints[1].data(), joints[2].data(),
                                        joints[3].data(), joints[4].data(), joints[5].data(),
                                        joints[6].data()};
            if (i % 173 == 17) state.q = nullptr;  // a missing field
            decided = runtime.update(state, contact, stamp, &decision);
        } else {
            decided = runtime.update(row.data(), i % 191 == 1 ? 3 : row.size(), contact, stamp,
                                     &decision);
        }
        decisions += decided;
        if (decided && decision.class_index >= 0) {
            const int k = decision.exit_index;
            if (k < 0 || k >= runtime.n_exits() || k >= kMaxExits ||
                (runtime.cascade() && !(decision.latency_ms >= runtime.exit_ms(k) - 1e-9)))
                ++bad_exits;
            else
                ++per_exit[k];
        } else if (decided && decision.exit_index != -1) {
            ++bad_exits;  // an abstention names no exit
        }
        (void)runtime.status();
    }
    counting = false;
    return decisions;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s BUNDLE\n", argv[0]);
        return 2;
    }
    // the counters see allocations and locks (else the test could not fail)
    pthread_mutex_t mutex = PTHREAD_MUTEX_INITIALIZER;
    counting = true;
    std::vector<int> *probe = new std::vector<int>(100);
    delete probe;
    void *raw = std::malloc(10);
    std::free(raw);
    pthread_mutex_lock(&mutex);
    pthread_mutex_unlock(&mutex);
    counting = false;
    expect(news >= 2 && mallocs >= 2 && locks == 1, "the counting allocator and lock count");
    news = mallocs = locks = 0;

    int cascade_exits_used = 0;
    for (const char *policy : {"skip", "hold", "abstain"}) {
        std::fill(std::begin(per_exit), std::end(per_exit), 0);
        skcontact::Options options;
        options.policy = skcontact::parse_policy(policy);
        counting = true;
        skcontact::Runtime runtime(argv[1], options);
        counting = false;
        expect(news > 0, "construction allocates (and is counted)");
        if (!runtime.realtime_safe()) {
            std::fprintf(stderr, "the bundle is not real-time safe (a torchscript node)\n");
            return 1;
        }
        for (bool raw : {false, true}) {
            news = mallocs = locks = 0;
            const long decisions = stream(runtime, 3000, raw);
            std::printf("policy %s, %s samples: %ld decisions, %ld new/delete, %ld malloc/free, "
                        "%ld mutex locks\n", policy, raw ? "robot state" : "channel", decisions,
                        news, mallocs, locks);
            expect(decisions >= 10, "the stream decided contacts");
            expect(news == 0, "no operator new / delete in update");
            expect(mallocs == 0, "no malloc / free in update");
            expect(locks == 0, "no mutex lock in update");
        }
        int exits_used = 0;
        for (long count : per_exit) exits_used += count > 0;
        std::printf("policy %s: decisions at %d of %d exits\n", policy, exits_used,
                    runtime.n_exits());
        expect(bad_exits == 0, "each decision at one of the exits (a cascade's in time)");
        if (runtime.cascade()) cascade_exits_used = std::max(cascade_exits_used, exits_used);
    }
    {
        skcontact::Runtime runtime(argv[1]);
        expect(!runtime.cascade() || cascade_exits_used >= 2, "a cascade decides at several exits");
    }
    if (failures) return 1;
    std::printf("ok\n");
    return 0;
}
