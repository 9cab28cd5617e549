// skcontact-replay: the reference program of the C++ runtime.
//
//   skcontact-replay [options] BUNDLE STREAM     replay a stream CSV, one line per decision
//   skcontact-replay --check BUNDLE              replay every golden stream of the bundle
//
// A decision line is "onset decided label p_1 ... p_k" (class probabilities in the bundle's
// class order, 9 significant digits), "onset decided label exit p_1 ... p_k" for an exit
// cascade (the deciding exit's index); an abstention is "onset decided - reason", the reason
// with underscores for spaces (history, bad_sample_in_window, model_output_not_finite).
// The last line starts with '#': counts and the wall time of the update calls, in
// microseconds, that brought a decision (decision_*) and of those that did not (update_*).
// --robot-rate feeds each row as the kept one of `decimation` robot-rate ticks (the others
// hold NaN and the opposite flag) through RobotStateDecimator: the decisions must not change.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "json.hpp"
#include "skcontact/runtime.hpp"

namespace {

using skcontact::Decision;

constexpr const char *kSignals[SKC_N_JOINTS] = {"tau_J", "tau_J_d", "q", "q_d",
                                                "dq", "dq_d", "tau_ext"};

[[noreturn]] void usage_error(const std::string &message) {
    std::cerr << "skcontact-replay: " << message << "\n"
              << "usage: skcontact-replay [--policy skip|hold|abstain] [--golden DECISIONS_CSV]\n"
                 "                        [--tolerance 1e-5] [--repeat N] [--robot-rate] [--quiet]\n"
                 "                        BUNDLE STREAM\n"
                 "       skcontact-replay --check [--tolerance 1e-5] BUNDLE\n";
    std::exit(2);
}

std::vector<std::string> split(const std::string &line) {
    std::vector<std::string> fields;
    std::string field;
    bool quoted = false;
    for (char c : line) {
        if (c == '"') quoted = !quoted;
        else if (c == ',' && !quoted) {
            fields.push_back(field);
            field.clear();
        } else if (c != '\r') field += c;
    }
    fields.push_back(field);
    return fields;
}

double parse_number(const std::string &text, const std::string &where) {
    std::size_t start = 0, end = text.size();
    while (start < end && text[start] == ' ') ++start;
    while (end > start && text[end - 1] == ' ') --end;
    if (start == end) return std::nan("");  // an empty field: a missing value
    if (text[start] == '+') ++start;
    double value = 0.0;
    auto result = std::from_chars(text.data() + start, text.data() + end, value);
    if (result.ec != std::errc() || result.ptr != text.data() + end)
        throw std::runtime_error(where + ": not a number: '" + text + "'");
    return value;
}

// A stream CSV: time, contact, <signal>_<joint> columns, one row per sample.
struct Stream {
    std::vector<double> time, values;  // values: row-major (row, signal, joint)
    std::vector<char> contact;
    std::vector<char> present;  // per signal: all of its 7 columns in the header
    std::size_t rows = 0;
};

Stream read_stream(const std::string &path) {
    std::ifstream file(path);
    if (!file) throw std::runtime_error("cannot read " + path);
    std::string line;
    if (!std::getline(file, line)) throw std::runtime_error(path + ": empty file");
    const auto header = split(line);
    if (header.size() < 2 || header[0] != "time" || header[1] != "contact")
        throw std::runtime_error(path + ": the header must start with time,contact");
    std::vector<int> slot(header.size(), -1);  // column -> signal * 7 + joint
    std::vector<int> seen(SKC_N_JOINTS * SKC_N_JOINTS, 0);
    for (std::size_t i = 2; i < header.size(); ++i) {
        const auto &name = header[i];
        const auto cut = name.rfind('_');
        int signal = -1, joint = -1;
        if (cut != std::string::npos) {
            for (int s = 0; s < SKC_N_JOINTS; ++s)
                if (name.compare(0, cut, kSignals[s]) == 0 && cut == std::strlen(kSignals[s])) signal = s;
            const std::string number = name.substr(cut + 1);
            if (number.size() == 1 && number[0] >= '1' && number[0] <= '7') joint = number[0] - '1';
        }
        if (signal < 0 || joint < 0)
            throw std::runtime_error(path + ": unknown column '" + name +
                                     "' (<signal>_<joint> with a signal of tau_J, tau_J_d, q, q_d, "
                                     "dq, dq_d, tau_ext and a joint 1-7 expected)");
        slot[i] = signal * SKC_N_JOINTS + joint;
        seen[slot[i]] += 1;
    }
    Stream stream;
    stream.present.assign(SKC_N_JOINTS, 1);
    for (int s = 0; s < SKC_N_JOINTS; ++s)
        for (int j = 0; j < SKC_N_JOINTS; ++j)
            if (seen[s * SKC_N_JOINTS + j] != 1) stream.present[s] = 0;
    std::size_t number = 1;
    while (std::getline(file, line)) {
        ++number;
        if (line.empty() || line == "\r") continue;
        const auto fields = split(line);
        const std::string where = path + " line " + std::to_string(number);
        if (fields.size() != header.size())
            throw std::runtime_error(where + ": " + std::to_string(fields.size()) + " fields, the header has " +
                                     std::to_string(header.size()));
        stream.time.push_back(parse_number(fields[0], where));
        const double contact = parse_number(fields[1], where);
        stream.contact.push_back(contact != 0.0 && !std::isnan(contact));
        const std::size_t base = stream.values.size();
        stream.values.resize(base + SKC_N_JOINTS * SKC_N_JOINTS, std::nan(""));
        for (std::size_t i = 2; i < fields.size(); ++i)
            stream.values[base + slot[i]] = parse_number(fields[i], where);
        ++stream.rows;
    }
    return stream;
}

struct Golden {
    long long onset, decided;
    std::string label, reason;
    int n_predictions;
    int exit = -1;  // -1: an abstention (empty), or no exit column
    std::vector<double> proba;
};

struct Decisions {
    bool has_exit = false;  // the file has an exit column (a cascade bundle's)
    std::vector<Golden> rows;
};

// A decisions CSV: onset, decided, label, n_predictions, reason, p_1 ... p_k and, for an
// exit cascade, exit; the columns found by name.
Decisions read_decisions(const std::string &path, std::size_t n_classes) {
    std::ifstream file(path);
    if (!file) throw std::runtime_error("cannot read " + path);
    std::string line;
    if (!std::getline(file, line)) throw std::runtime_error(path + ": empty file");
    const auto header = split(line);
    auto column = [&](const std::string &name) -> int {
        const auto found = std::find(header.begin(), header.end(), name);
        return found == header.end() ? -1 : static_cast<int>(found - header.begin());
    };
    const int onset = column("onset"), decided = column("decided"), label = column("label"),
              n_predictions = column("n_predictions"), reason = column("reason"),
              exit = column("exit");
    std::vector<int> proba;
    for (std::size_t k = 1; k <= n_classes; ++k) proba.push_back(column("p_" + std::to_string(k)));
    const bool complete = std::min({onset, decided, label, n_predictions, reason,
                                    *std::min_element(proba.begin(), proba.end())}) >= 0;
    if (!complete || header.size() != 5 + n_classes + (exit >= 0 ? 1 : 0))
        throw std::runtime_error(path + ": columns onset,decided,label,n_predictions,reason,p_1.. p_" +
                                 std::to_string(n_classes) + " (and exit, for a cascade) expected");
    Decisions decisions;
    decisions.has_exit = exit >= 0;
    std::size_t number = 1;
    while (std::getline(file, line)) {
        ++number;
        if (line.empty() || line == "\r") continue;
        const auto f = split(line);
        const std::string where = path + " line " + std::to_string(number);
        if (f.size() != header.size()) throw std::runtime_error(where + ": wrong number of fields");
        Golden g;
        g.onset = static_cast<long long>(parse_number(f[onset], where));
        g.decided = static_cast<long long>(parse_number(f[decided], where));
        g.label = f[label];
        g.n_predictions = static_cast<int>(parse_number(f[n_predictions], where));
        g.reason = f[reason];
        if (exit >= 0 && !f[exit].empty()) g.exit = static_cast<int>(parse_number(f[exit], where));
        if (!g.label.empty())
            for (int k : proba) g.proba.push_back(parse_number(f[k], where));
        decisions.rows.push_back(g);
    }
    return decisions;
}

struct Replay {
    std::vector<Decision> decisions;  // of the first pass
    skcontact::Status status{};       // at the end of the first pass
    std::vector<double> decision_us, update_us;
};

// robot_rate: every row is the kept tick of `decimation` robot states (1 kHz for a 200 Hz
// model): the others carry NaN values, the opposite contact flag and their own time
// stamps, and go through RobotStateDecimator, which must drop them.
Replay replay(skcontact::Runtime &runtime, const Stream &stream, int repeat, bool robot_rate) {
    Replay result;
    result.update_us.reserve(stream.rows * repeat);
    const std::size_t width = SKC_N_JOINTS * SKC_N_JOINTS;
    const int ticks = robot_rate ? runtime.decimation() : 1;
    const double tick_s = runtime.period_ms() / 1000.0 / ticks;
    std::vector<double> dropped(width, std::nan(""));
    skcontact::RobotStateDecimator decimator(runtime);
    for (int pass = 0; pass < repeat; ++pass) {
        runtime.reset();
        decimator.reset();
        for (std::size_t i = 0; i < stream.rows; ++i) {
            for (int k = 0; k < ticks; ++k) {
                const double *v = k == 0 ? stream.values.data() + i * width : dropped.data();
                auto field = [&](int s) { return stream.present[s] ? v + s * SKC_N_JOINTS : nullptr; };
                const skcontact::RobotState state{field(0), field(1), field(2), field(3),
                                                  field(4), field(5), field(6)};
                const std::optional<double> time = stream.time[i] + k * tick_s;
                const bool contact = (stream.contact[i] != 0) == (k == 0);
                Decision decision;
                const auto started = std::chrono::steady_clock::now();
                const bool decided = robot_rate ? decimator.tick(state, contact, time, &decision)
                                                : runtime.update(state, contact, time, &decision);
                const double us = std::chrono::duration<double, std::micro>(
                                      std::chrono::steady_clock::now() - started).count();
                if (k == 0) (decided ? result.decision_us : result.update_us).push_back(us);
                if (decided && pass == 0) result.decisions.push_back(decision);
            }
        }
        if (pass == 0) result.status = runtime.status();
    }
    return result;
}

std::string reason_token(int reason) {
    std::string text = skc_reason_text(reason);
    std::replace(text.begin(), text.end(), ' ', '_');
    return text;
}

// numpy.percentile's default (linear interpolation)
double percentile(std::vector<double> values, double q) {
    if (values.empty()) return std::nan("");
    std::sort(values.begin(), values.end());
    const double position = q / 100.0 * double(values.size() - 1);
    const std::size_t low = static_cast<std::size_t>(std::floor(position));
    const std::size_t high = std::min(low + 1, values.size() - 1);
    return values[low] + (values[high] - values[low]) * (position - double(low));
}

void print_decisions(const skcontact::Runtime &runtime, const std::vector<Decision> &decisions) {
    char number[40];
    for (const auto &d : decisions) {
        std::string line = std::to_string(d.onset_sample) + " " + std::to_string(d.decided_sample) + " ";
        if (d.class_index < 0) {
            line += "- " + reason_token(d.reason);
        } else {
            line += runtime.classes()[d.class_index];
            if (runtime.cascade()) line += " " + std::to_string(d.exit_index);
            for (int k = 0; k < d.n_classes; ++k) {
                std::snprintf(number, sizeof number, " %.9g", d.proba[k]);
                line += number;
            }
        }
        std::cout << line << "\n";
    }
}

void print_summary(const skcontact::Runtime &runtime, const Replay &r, std::size_t rows, int repeat) {
    std::size_t abstained = 0;
    for (const auto &d : r.decisions) abstained += d.class_index < 0;
    const skcontact::Status &s = r.status;
    char text[768];
    std::snprintf(text, sizeof text,
                  "# samples %zu passes %d decisions %zu abstentions %zu bad_shape %lld bad_nan %lld "
                  "bad_time %lld bad_gap %lld stuck_contacts %lld timed_decisions %zu "
                  "timed_updates %zu decision_p50_us %.2f decision_p99_us %.2f decision_max_us %.2f "
                  "update_p50_us %.3f update_p99_us %.3f update_max_us %.2f policy %s realtime_safe %d",
                  rows, repeat, r.decisions.size(), abstained, (long long)s.bad_samples[0],
                  (long long)s.bad_samples[1], (long long)s.bad_samples[2],
                  (long long)s.bad_samples[3], (long long)s.stuck_contacts,
                  r.decision_us.size(), r.update_us.size(),
                  percentile(r.decision_us, 50), percentile(r.decision_us, 99),
                  r.decision_us.empty() ? std::nan("") : *std::max_element(r.decision_us.begin(), r.decision_us.end()),
                  percentile(r.update_us, 50), percentile(r.update_us, 99),
                  r.update_us.empty() ? std::nan("") : *std::max_element(r.update_us.begin(), r.update_us.end()),
                  skcontact::policy_name(runtime.policy()), runtime.realtime_safe() ? 1 : 0);
    std::cout << text << std::endl;
}

// Compares with a golden decisions CSV; prints each mismatch to stderr; true when equal.
bool compare(const skcontact::Runtime &runtime, const std::vector<Decision> &got,
             const Decisions &golden, double tolerance, const std::string &name) {
    if (runtime.cascade() && !golden.has_exit)
        throw std::runtime_error(name + ": a cascade bundle's decisions CSV has an exit column");
    const std::vector<Golden> &want = golden.rows;
    std::size_t bad = 0;
    auto report = [&](std::size_t i, const std::string &what) {
        if (++bad <= 20) std::cerr << name << ": decision " << i << ": " << what << "\n";
    };
    if (got.size() != want.size())
        report(std::min(got.size(), want.size()), std::to_string(got.size()) + " decisions, the golden file has " +
                                                      std::to_string(want.size()));
    double worst = 0.0;
    for (std::size_t i = 0; i < std::min(got.size(), want.size()); ++i) {
        const Decision &d = got[i];
        const Golden &g = want[i];
        const std::string label = d.class_index < 0 ? "" : runtime.classes()[d.class_index];
        const std::string reason = skc_reason_text(d.reason);
        const bool same_exit = !golden.has_exit || d.exit_index == g.exit;
        if (d.onset_sample != g.onset || d.decided_sample != g.decided || label != g.label ||
            d.n_predictions != g.n_predictions || reason != g.reason || !same_exit) {
            report(i, "got onset " + std::to_string(d.onset_sample) + " decided " +
                          std::to_string(d.decided_sample) + " label '" + label + "' n_predictions " +
                          std::to_string(d.n_predictions) + " reason '" + reason + "' exit " +
                          std::to_string(d.exit_index) + ", golden " + std::to_string(g.onset) +
                          " " + std::to_string(g.decided) + " '" + g.label + "' " +
                          std::to_string(g.n_predictions) + " '" + g.reason + "' " +
                          std::to_string(g.exit));
            continue;
        }
        for (std::size_t k = 0; k < g.proba.size(); ++k) {
            const double diff = std::fabs(d.proba[k] - g.proba[k]);
            worst = std::max(worst, diff);
            if (!(diff <= tolerance))
                report(i, "p_" + std::to_string(k + 1) + " " + std::to_string(d.proba[k]) + " vs golden " +
                              std::to_string(g.proba[k]));
        }
    }
    char text[160];
    std::snprintf(text, sizeof text, "%s: %zu decisions, %s (largest probability difference %.3g)",
                  name.c_str(), got.size(), bad ? "MISMATCH" : "equal", worst);
    std::cerr << text << "\n";
    return bad == 0;
}

int check_bundle(const std::string &dir, double tolerance) {
    std::ifstream file(dir + "/manifest.json");
    if (!file) throw std::runtime_error("cannot read " + dir + "/manifest.json");
    std::stringstream text;
    text << file.rdbuf();
    const auto root = skcontact::json::Value::parse(text.str());
    const auto &goldens = root.at("golden", "manifest").array("manifest.golden");
    if (goldens.empty()) throw std::runtime_error(dir + ": the manifest lists no golden streams");
    bool all = true;
    for (std::size_t i = 0; i < goldens.size(); ++i) {
        const std::string path = "manifest.golden[" + std::to_string(i) + "]";
        const auto &g = goldens[i];
        skcontact::Options options;
        options.policy = skcontact::parse_policy(g.at("policy", path).string(path + ".policy"));
        skcontact::Runtime runtime(dir, options);
        const std::string stream_name = g.at("stream", path).string(path + ".stream");
        const Stream stream = read_stream(dir + "/" + stream_name);
        const auto want = read_decisions(dir + "/" + g.at("decisions", path).string(path + ".decisions"),
                                         runtime.classes().size());
        const Replay r = replay(runtime, stream, 1, false);
        all = compare(runtime, r.decisions, want, tolerance, stream_name) && all;
    }
    return all ? 0 : 1;
}

}  // namespace

int main(int argc, char **argv) {
    std::vector<std::string> positional;
    std::optional<std::string> policy, golden;
    double tolerance = 1e-5;
    int repeat = 1;
    bool quiet = false, check = false, robot_rate = false;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&](const char *name) -> std::string {
            if (i + 1 >= argc) usage_error(std::string(name) + " needs a value");
            return argv[++i];
        };
        if (arg == "--policy") policy = value("--policy");
        else if (arg == "--golden") golden = value("--golden");
        else if (arg == "--tolerance") tolerance = std::atof(value("--tolerance").c_str());
        else if (arg == "--repeat") repeat = std::atoi(value("--repeat").c_str());
        else if (arg == "--quiet") quiet = true;
        else if (arg == "--check") check = true;
        else if (arg == "--robot-rate") robot_rate = true;
        else if (arg == "-h" || arg == "--help") usage_error("help");
        else if (arg.size() > 1 && arg[0] == '-') usage_error("unknown option " + arg);
        else positional.push_back(arg);
    }
    if (repeat < 1) usage_error("--repeat must be >= 1");
    if (!(tolerance >= 0)) usage_error("--tolerance must be >= 0");
    try {
        if (check) {
            if (positional.size() != 1) usage_error("--check takes one BUNDLE");
            return check_bundle(positional[0], tolerance);
        }
        if (positional.size() != 2) usage_error("BUNDLE and STREAM expected");
        skcontact::Options options;
        if (policy) options.policy = skcontact::parse_policy(*policy);
        skcontact::Runtime runtime(positional[0], options);
        const Stream stream = read_stream(positional[1]);
        const Replay r = replay(runtime, stream, repeat, robot_rate);
        if (!quiet) print_decisions(runtime, r.decisions);
        print_summary(runtime, r, stream.rows, repeat);
        if (golden) {
            const auto want = read_decisions(*golden, runtime.classes().size());
            return compare(runtime, r.decisions, want, tolerance, *golden) ? 0 : 1;
        }
    } catch (const std::exception &error) {
        std::cerr << "skcontact-replay: " << error.what() << "\n";
        return 2;
    }
    return 0;
}
