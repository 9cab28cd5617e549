#include "exit.hpp"

#include <cmath>

#include "manifest.hpp"
#include "skcontact/skcontact.h"

namespace skcontact {

namespace {

// The vote object (schema: "vote"); n_windows is the schedule's.
VoteRules read_rules(const json::Value &spec, const std::string &path, int n_windows,
                     int n_classes, bool early_rules) {
    namespace m = manifest;
    VoteRules rules;
    const std::string kind = m::string(spec, "kind", path);
    if (kind != "hard" && kind != "soft") m::invalid(path + ".kind", "'hard' or 'soft' expected");
    rules.hard = kind == "hard";
    rules.n_votes = m::small_integer(spec, "n_predictions", path);
    if (n_windows < 1 || rules.n_votes != n_windows)
        m::invalid(path + ".n_predictions", "equal to schedule.n_windows (" +
                                                std::to_string(n_windows) + ", >= 1) expected");
    rules.n_classes = n_classes;
    rules.early_stop = m::boolean(spec, "early_stop", path);
    const auto &confidence = m::at(spec, "confidence", path);
    rules.has_confidence = !confidence.is_null();
    if (rules.has_confidence) rules.confidence = confidence.number(path + ".confidence");
    rules.min_predictions = m::small_integer(spec, "min_predictions", path);
    if (rules.min_predictions < 1 || rules.min_predictions > rules.n_votes)
        m::invalid(path + ".min_predictions", "1 to n_predictions expected");
    const auto &priority = m::at(spec, "priority_class", path);
    if (!priority.is_null()) {
        const long long index = priority.integer(path + ".priority_class");
        if (index < 0 || index >= n_classes)
            m::invalid(path + ".priority_class",
                       "a class index in [0, " + std::to_string(n_classes) + ") expected");
        rules.priority = static_cast<int>(index);
        rules.priority_threshold = m::number(spec, "priority_threshold", path);
    }
    if (!early_rules && (rules.early_stop || rules.has_confidence || rules.priority >= 0))
        m::invalid(path, "a cascade exit's vote has no early rules (early_stop false, "
                         "confidence and priority_class null expected): the cascade's rule "
                         "decides when it stops");
    return rules;
}

}  // namespace

Exit::Exit(const json::Value &schedule, const json::Value &vote_spec, const json::Value &model,
           const std::string &path, const ExitContext &context, bool early_rules)
    : vote(read_rules(vote_spec, path + ".vote",
                      manifest::small_integer(schedule, "n_windows", path + ".schedule"),
                      context.n_classes, early_rules)),
      n_channels_(context.n_channels) {
    namespace m = manifest;
    const std::string at = path + ".schedule";
    length = m::small_integer(schedule, "length", at);
    offset = m::small_integer(schedule, "offset", at);
    step = m::small_integer(schedule, "step", at);
    n_windows = m::small_integer(schedule, "n_windows", at);
    onset_index = m::small_integer(schedule, "onset_index", at);
    if (length < 1 || step < 1 || n_windows < 1)
        m::invalid(at, "length, step and n_windows >= 1 expected");

    const std::string model_path = path + ".model";
    if (m::integer(model, "n_channels", model_path) != context.n_channels ||
        m::integer(model, "length", model_path) != length ||
        m::integer(model, "n_classes", model_path) != context.n_classes)
        m::invalid(model_path, "n_channels, length and n_classes must equal channels.n_channels, "
                               "schedule.length and the number of classes");
    const ArrayStore arrays(m::at(model, "arrays", model_path), model_path + ".arrays",
                            context.weights, "weights.bin");
    const BuildContext build{arrays, context.bundle_dir, context.torch_threads};
    model_ = build_node(m::at(model, "graph", model_path), model_path + ".graph",
                        {context.n_channels, length}, build);
    if (model_->out_shape != Shape{context.n_classes})
        m::invalid(model_path + ".graph",
                   "outputs " + shape_text(model_->out_shape) + ", (" +
                       std::to_string(context.n_classes) + ",) class probabilities expected");
    input_.assign(static_cast<std::size_t>(context.n_channels) * length, 0.0f);
    output_.assign(context.n_classes, 0.0f);
    for (int i = 0; i < 3; ++i) model_->forward(input_.data(), output_.data());  // warm the caches
}

void Exit::start(std::int64_t onset) noexcept {
    next_end = onset + offset;
    n_seen = 0;
    mark = SKC_REASON_NONE;
    vote.reset();
}

bool Exit::predict(const float *first) noexcept {
    for (int t = 0; t < length; ++t) {
        const float *sample = first + std::size_t(t) * n_channels_;
        for (int c = 0; c < n_channels_; ++c) input_[std::size_t(c) * length + t] = sample[c];
    }
    model_->forward(input_.data(), output_.data());
    for (float p : output_)
        if (!std::isfinite(p)) return false;
    vote.add(output_.data());
    return true;
}

}  // namespace skcontact
