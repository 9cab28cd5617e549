#include "model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "skcontact/runtime.hpp"

// x86-64 builds get AVX2 copies of the hot loops, picked at load time on CPUs that have it
// (no FMA: one rounding per operation, as without the clones)
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__GLIBC__)
#define SKCONTACT_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SKCONTACT_VECTOR_CLONES
#endif

namespace skcontact {

namespace {

[[noreturn]] void bad(const std::string &path, const std::string &message) {
    throw BundleError(path + ": " + message);
}

// json::Error of these accessors becomes a BundleError where the manifest is read
const json::Value &field(const json::Value &spec, const char *key, const std::string &path) {
    return spec.at(key, path);
}

long long integer_field(const json::Value &spec, const char *key, const std::string &path) {
    return spec.at(key, path).integer(path + "." + key);
}

const std::vector<json::Value> &array_field(const json::Value &spec, const char *key,
                                            const std::string &path) {
    return spec.at(key, path).array(path + "." + key);
}

void expect_shape(const Shape &got, const Shape &want, const std::string &path, const char *what) {
    if (got != want)
        bad(path, std::string(what) + " of shape " + shape_text(want) + " expected, got " +
                      shape_text(got));
}

// first maximum, as torch's / numpy's argmax
int argmax(const float *v, std::size_t n) noexcept {
    std::size_t best = 0;
    for (std::size_t i = 1; i < n; ++i)
        if (v[i] > v[best]) best = i;
    return static_cast<int>(best);
}

// -- nodes -----------------------------------------------------------------------------

class Chain final : public Node {
public:
    Chain(const json::Value &spec, const std::string &path, const Shape &shape,
          const BuildContext &context) {
        const auto &steps = array_field(spec, "steps", path);
        if (steps.empty()) bad(path + ".steps", "a chain needs at least one step");
        Shape current = shape;
        for (std::size_t i = 0; i < steps.size(); ++i) {
            steps_.push_back(build_node(steps[i], path + ".steps[" + std::to_string(i) + "]",
                                        current, context));
            current = steps_.back()->out_shape;
            if (i + 1 < steps.size()) buffers_.emplace_back(shape_size(current));
        }
        in_shape = shape;
        out_shape = current;
    }

    void forward(const float *in, float *out) noexcept override {
        const float *x = in;
        for (std::size_t i = 0; i < steps_.size(); ++i) {
            float *y = i + 1 < steps_.size() ? buffers_[i].data() : out;
            steps_[i]->forward(x, y);
            x = y;
        }
    }

    bool realtime_safe() const override {
        for (const auto &step : steps_)
            if (!step->realtime_safe()) return false;
        return true;
    }

private:
    std::vector<std::unique_ptr<Node>> steps_;
    std::vector<std::vector<float>> buffers_;
};

class Mean final : public Node {
public:
    Mean(const json::Value &spec, const std::string &path, const Shape &shape,
         const BuildContext &context) {
        const auto &members = array_field(spec, "members", path);
        if (members.empty()) bad(path + ".members", "a mean needs at least one member");
        for (std::size_t i = 0; i < members.size(); ++i) {
            std::string where = path + ".members[" + std::to_string(i) + "]";
            members_.push_back(build_node(members[i], where, shape, context));
            if (members_.back()->out_shape != members_.front()->out_shape)
                bad(where, "outputs " + shape_text(members_.back()->out_shape) +
                               ", the first member " + shape_text(members_.front()->out_shape));
        }
        in_shape = shape;
        out_shape = members_.front()->out_shape;
        part_.resize(shape_size(out_shape));
    }

    void forward(const float *in, float *out) noexcept override {
        // as torch: total = m0 + m1 + ..., then total / n (float32)
        const std::size_t n = part_.size();
        members_[0]->forward(in, out);
        for (std::size_t m = 1; m < members_.size(); ++m) {
            members_[m]->forward(in, part_.data());
            for (std::size_t i = 0; i < n; ++i) out[i] = out[i] + part_[i];
        }
        const float count = static_cast<float>(members_.size());
        for (std::size_t i = 0; i < n; ++i) out[i] = out[i] / count;
    }

    bool realtime_safe() const override {
        for (const auto &member : members_)
            if (!member->realtime_safe()) return false;
        return true;
    }

private:
    std::vector<std::unique_ptr<Node>> members_;
    std::vector<float> part_;
};

class ChannelAffine final : public Node {
public:
    ChannelAffine(const json::Value &spec, const std::string &path, const Shape &shape,
                  const BuildContext &context) {
        if (shape.size() != 2) bad(path, "takes (n_channels, length), got " + shape_text(shape));
        Shape column{shape[0], 1};
        mean_ = context.arrays.floats(field(spec, "mean", path), path + ".mean", column);
        scale_ = context.arrays.floats(field(spec, "scale", path), path + ".scale", column);
        in_shape = out_shape = shape;
    }

    void forward(const float *in, float *out) noexcept override {
        const std::size_t channels = mean_.size(), length = in_shape[1];
        for (std::size_t c = 0; c < channels; ++c) {
            const float m = mean_[c], s = scale_[c];
            const float *x = in + c * length;
            float *y = out + c * length;
            for (std::size_t t = 0; t < length; ++t) y[t] = (x[t] - m) / s;
        }
    }

private:
    std::vector<float> mean_, scale_;
};

// HydraFeatures.forward: per representation (series, first difference), dilation and group,
// the group's channels summed, convolved with the group's kernels (zero padding, same
// length); at every time point the largest response adds itself to its kernel's count and
// the smallest adds one to another. Output per dilation: series wins, losses, then the
// difference's, each (n_groups, n_kernels).
class Hydra final : public Node {
public:
    Hydra(const json::Value &spec, const std::string &path, const Shape &shape,
          const BuildContext &context) {
        if (shape.size() != 2 || shape[1] < 2)
            bad(path, "takes (n_channels, length >= 2), got " + shape_text(shape));
        channels_ = static_cast<std::size_t>(shape[0]);
        length_ = static_cast<std::size_t>(shape[1]);
        for (const auto &d : array_field(spec, "dilations", path)) {
            const long long dilation = d.integer(path + ".dilations");
            if (dilation < 1) bad(path + ".dilations", "dilations must be >= 1");
            dilations_.push_back(static_cast<std::size_t>(dilation));
        }
        if (dilations_.empty()) bad(path + ".dilations", "at least one dilation expected");
        groups_ = static_cast<std::size_t>(integer_field(spec, "n_groups", path));
        kernels_ = static_cast<std::size_t>(integer_field(spec, "n_kernels", path));
        taps_ = static_cast<std::size_t>(integer_field(spec, "kernel_length", path));
        if (groups_ < 1 || kernels_ < 1 || taps_ < 1 || taps_ % 2 == 0)
            bad(path, "n_groups, n_kernels >= 1 and an odd kernel_length expected");
        const auto &kernels = array_field(spec, "kernels", path);
        if (kernels.size() != dilations_.size())
            bad(path + ".kernels", "one array per dilation expected (" +
                                       std::to_string(dilations_.size()) + "), got " +
                                       std::to_string(kernels.size()));
        Shape kernel_shape{2, (long long)(groups_ * kernels_), 1, (long long)taps_};
        for (std::size_t i = 0; i < kernels.size(); ++i) {
            auto values = context.arrays.floats(
                kernels[i], path + ".kernels[" + std::to_string(i) + "]", kernel_shape);
            weights_.insert(weights_.end(), values.begin(), values.end());
        }
        const auto &groups = array_field(spec, "groups", path);
        if (groups.size() != 2) bad(path + ".groups", "two arrays expected (series, difference)");
        for (int r = 0; r < 2; ++r) {
            std::string where = path + ".groups[" + std::to_string(r) + "]";
            Shape got = context.arrays.shape(groups[r], where);
            if (got.size() != 2 || got[0] != (long long)(dilations_.size() * groups_) || got[1] < 1)
                bad(where, "shape (n_dilations * n_groups, c) = (" +
                               std::to_string(dilations_.size() * groups_) + ", c) expected, got " +
                               shape_text(got));
            if (r == 1 && got[1] != (long long)per_group_)
                bad(where, "the same c as groups[0] expected");
            per_group_ = static_cast<std::size_t>(got[1]);
            auto indices = context.arrays.integers(groups[r], where);
            for (auto index : indices)
                if (index < 0 || index >= (long long)channels_)
                    bad(where, "channel index " + std::to_string(index) + " outside [0, " +
                                   std::to_string(channels_) + ")");
            channel_index_[r].assign(indices.begin(), indices.end());
        }
        std::size_t widest = 0;
        for (auto d : dilations_) widest = std::max(widest, (taps_ - 1) * d);
        difference_.resize(channels_ * (length_ - 1));
        padded_.resize(length_ + widest);
        response_.resize(kernels_ * length_);
        largest_.resize(length_);
        smallest_.resize(length_);
        winner_.resize(length_);
        loser_.resize(length_);
        in_shape = shape;
        out_shape = {(long long)(dilations_.size() * 4 * groups_ * kernels_)};
    }

    void forward(const float *in, float *out) noexcept override {
        const std::size_t n_out = static_cast<std::size_t>(out_shape[0]);
        std::memset(out, 0, n_out * sizeof(float));
        for (std::size_t c = 0; c < channels_; ++c) {
            const float *x = in + c * length_;
            float *dx = difference_.data() + c * (length_ - 1);
            for (std::size_t t = 0; t + 1 < length_; ++t) dx[t] = x[t + 1] - x[t];
        }
        const std::size_t hk = groups_ * kernels_;
        for (int r = 0; r < 2; ++r) {
            const float *series = r == 0 ? in : difference_.data();
            const std::size_t n = length_ - r;
            for (std::size_t i = 0; i < dilations_.size(); ++i) {
                const std::size_t d = dilations_[i];
                const std::size_t pad = (taps_ - 1) * d / 2;
                const float *kernels = weights_.data() + ((i * 2 + r) * hk) * taps_;
                for (std::size_t g = 0; g < groups_; ++g) {
                    group(series, n, d, pad, channel_index_[r].data() + (i * groups_ + g) * per_group_,
                          kernels + g * kernels_ * taps_,
                          out + i * 4 * hk + r * 2 * hk + g * kernels_);
                }
            }
        }
    }

private:
    void group(const float *series, std::size_t n, std::size_t d, std::size_t pad,
               const std::int64_t *chosen, const float *kernels, float *counts) noexcept {
        // the group's channels summed (in their order), with zero padding on both sides
        float *__restrict buffer = padded_.data();
        std::memset(buffer, 0, (n + 2 * pad) * sizeof(float));
        float *__restrict centre = buffer + pad;
        const float *first = series + chosen[0] * n;
        for (std::size_t t = 0; t < n; ++t) centre[t] = first[t];
        for (std::size_t c = 1; c < per_group_; ++c) {
            const float *row = series + chosen[c] * n;
            for (std::size_t t = 0; t < n; ++t) centre[t] += row[t];
        }
        // each kernel's response, its taps added in order (0 + w_0 x_0 + w_1 x_1 + ...)
        for (std::size_t k = 0; k < kernels_; ++k) {
            float *response = response_.data() + k * n;
            if (taps_ == 9) convolve<9>(buffer, kernels + k * 9, d, n, response);
            else convolve_any(buffer, kernels + k * taps_, taps_, d, n, response);
        }
        // the kernels compete at every time point (first maximum / minimum wins)
        compete(response_.data(), kernels_, n, largest_.data(), smallest_.data(),
                winner_.data(), loser_.data());
        // the counts, added in time order (torch's scatter-add)
        float *wins = counts, *losses = counts + groups_ * kernels_;
        for (std::size_t t = 0; t < n; ++t) {
            wins[winner_[t]] += largest_[t];
            losses[loser_[t]] += 1.0f;
        }
    }

    SKCONTACT_VECTOR_CLONES static void compete(const float *__restrict response,
                                                std::size_t kernels, std::size_t n,
                                                float *__restrict largest,
                                                float *__restrict smallest,
                                                std::int32_t *__restrict winner,
                                                std::int32_t *__restrict loser) noexcept {
        for (std::size_t t = 0; t < n; ++t) {
            largest[t] = smallest[t] = response[t];
            winner[t] = loser[t] = 0;
        }
        for (std::size_t k = 1; k < kernels; ++k) {
            const float *row = response + k * n;
            const std::int32_t index = static_cast<std::int32_t>(k);
            // branch-free selections (masks), so that the loop vectorises as a whole
            for (std::size_t t = 0; t < n; ++t) {
                const float v = row[t], high = largest[t], low = smallest[t];
                const std::int32_t above = -static_cast<std::int32_t>(v > high);
                const std::int32_t below = -static_cast<std::int32_t>(v < low);
                largest[t] = std::max(high, v);  // v where v > high: the first maximum stays
                smallest[t] = std::min(low, v);
                winner[t] = (index & above) | (winner[t] & ~above);
                loser[t] = (index & below) | (loser[t] & ~below);
            }
        }
    }

    // the taps a compile-time constant: the time loop vectorises with the taps unrolled
    template <int Taps>
    SKCONTACT_VECTOR_CLONES static void convolve(const float *__restrict x, const float *__restrict w,
                                                 std::size_t d, std::size_t n,
                                                 float *__restrict out) noexcept {
        for (std::size_t t = 0; t < n; ++t) {
            float total = 0.0f;
            for (int j = 0; j < Taps; ++j) total += w[j] * x[t + j * d];
            out[t] = total;
        }
    }

    static void convolve_any(const float *__restrict x, const float *__restrict w,
                             std::size_t taps, std::size_t d, std::size_t n,
                             float *__restrict out) noexcept {
        for (std::size_t t = 0; t < n; ++t) {
            float total = 0.0f;
            for (std::size_t j = 0; j < taps; ++j) total += w[j] * x[t + j * d];
            out[t] = total;
        }
    }

    std::size_t channels_ = 0, length_ = 0, groups_ = 0, kernels_ = 0, taps_ = 0,
                per_group_ = 0;
    std::vector<std::size_t> dilations_;
    std::vector<float> weights_;  // (dilation, representation, group * kernel, tap)
    std::vector<std::int64_t> channel_index_[2];
    std::vector<float> difference_, padded_, response_, largest_, smallest_;
    std::vector<std::int32_t> winner_, loser_;
};

class SignedSqrt final : public Node {
public:
    explicit SignedSqrt(const Shape &shape) { in_shape = out_shape = shape; }

    void forward(const float *in, float *out) noexcept override {
        const std::size_t n = shape_size(in_shape);
        // sign(v) * sqrt(|v|): the same value, signed zeros and NaN included
        for (std::size_t i = 0; i < n; ++i) out[i] = std::copysign(std::sqrt(std::fabs(in[i])), in[i]);
    }
};

class Affine final : public Node {
public:
    Affine(const json::Value &spec, const std::string &path, const Shape &shape,
           const BuildContext &context) {
        if (shape.size() != 1) bad(path, "takes a vector, got " + shape_text(shape));
        scale_ = context.arrays.floats(field(spec, "scale", path), path + ".scale", shape);
        shift_ = context.arrays.floats(field(spec, "shift", path), path + ".shift", shape);
        in_shape = out_shape = shape;
    }

    void forward(const float *in, float *out) noexcept override {
        for (std::size_t i = 0; i < scale_.size(); ++i) out[i] = in[i] * scale_[i] + shift_[i];
    }

private:
    std::vector<float> scale_, shift_;
};

class Linear final : public Node {
public:
    Linear(const json::Value &spec, const std::string &path, const Shape &shape,
           const BuildContext &context) {
        if (shape.size() != 1) bad(path, "takes a vector, got " + shape_text(shape));
        Shape got = context.arrays.shape(field(spec, "weight", path), path + ".weight");
        if (got.size() != 2 || got[1] != shape[0])
            bad(path + ".weight", "shape (out, " + std::to_string(shape[0]) + ") expected, got " +
                                      shape_text(got));
        weight_ = context.arrays.floats(field(spec, "weight", path), path + ".weight");
        bias_ = context.arrays.floats(field(spec, "bias", path), path + ".bias", {got[0]});
        in_shape = shape;
        out_shape = {got[0]};
    }

    void forward(const float *in, float *out) noexcept override {
        const std::size_t n = static_cast<std::size_t>(in_shape[0]);
        for (std::size_t o = 0; o < bias_.size(); ++o)
            out[o] = static_cast<float>(dot(weight_.data() + o * n, in, n) + double(bias_[o]));
    }

    // in double, in 8 interleaved partial sums (a fixed order: the same result every call)
    SKCONTACT_VECTOR_CLONES static double dot(const float *__restrict w,
                                              const float *__restrict x, std::size_t n) noexcept {
        double part[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        std::size_t i = 0;
        for (; i + 8 <= n; i += 8)
            for (int j = 0; j < 8; ++j) part[j] += double(w[i + j]) * double(x[i + j]);
        double total = ((part[0] + part[1]) + (part[2] + part[3])) +
                       ((part[4] + part[5]) + (part[6] + part[7]));
        for (; i < n; ++i) total += double(w[i]) * double(x[i]);
        return total;
    }

private:
    std::vector<float> weight_, bias_;
};

// DecisionOutput: one-hot rows of the arg-max (two classes: one column, positive meaning the
// second class), the logistic of one column, or the softmax.
class DecisionNode final : public Node {
public:
    enum class Kind { OneHot, Sigmoid, Softmax };

    DecisionNode(const json::Value &spec, const std::string &path, const Shape &shape) {
        const std::string kind = spec.at("kind", path).string(path + ".kind");
        classes_ = static_cast<std::size_t>(integer_field(spec, "n_classes", path));
        if (classes_ < 2) bad(path + ".n_classes", "at least 2 expected");
        if (kind == "onehot") kind_ = Kind::OneHot;
        else if (kind == "sigmoid") kind_ = Kind::Sigmoid;
        else if (kind == "softmax") kind_ = Kind::Softmax;
        else bad(path + ".kind", "'onehot', 'sigmoid' or 'softmax' expected, got '" + kind + "'");
        if (kind_ == Kind::Sigmoid && classes_ != 2)
            bad(path, "a sigmoid decides between 2 classes");
        const long long columns = (kind_ == Kind::Sigmoid || (kind_ == Kind::OneHot && classes_ == 2))
                                      ? 1 : (long long)classes_;
        expect_shape(shape, {columns}, path, "decision values");
        in_shape = shape;
        out_shape = {(long long)classes_};
    }

    void forward(const float *in, float *out) noexcept override {
        if (kind_ == Kind::Sigmoid) {
            const float p = 1.0f / (1.0f + std::exp(-in[0]));
            out[0] = 1.0f - p;
            out[1] = p;
            return;
        }
        if (kind_ == Kind::Softmax) {
            float top = in[0];
            for (std::size_t i = 1; i < classes_; ++i) top = std::max(top, in[i]);
            float total = 0.0f;
            for (std::size_t i = 0; i < classes_; ++i) total += (out[i] = std::exp(in[i] - top));
            for (std::size_t i = 0; i < classes_; ++i) out[i] /= total;
            return;
        }
        int chosen;
        if (classes_ == 2) chosen = in[0] > 0.0f ? 1 : 0;  // argmax of (0, z), first on ties
        else chosen = argmax(in, classes_);
        for (std::size_t i = 0; i < classes_; ++i) out[i] = i == std::size_t(chosen) ? 1.0f : 0.0f;
    }

private:
    Kind kind_ = Kind::OneHot;
    std::size_t classes_ = 0;
};

class Columns final : public Node {
public:
    Columns(const json::Value &spec, const std::string &path, const Shape &shape,
            const BuildContext &context) {
        if (shape.size() != 1) bad(path, "takes a vector, got " + shape_text(shape));
        Shape got = context.arrays.shape(field(spec, "placement", path), path + ".placement");
        if (got.size() != 2 || got[0] != shape[0])
            bad(path + ".placement", "shape (" + std::to_string(shape[0]) +
                                         ", n_classes) expected, got " + shape_text(got));
        placement_ = context.arrays.floats(field(spec, "placement", path), path + ".placement");
        in_shape = shape;
        out_shape = {got[1]};
    }

    void forward(const float *in, float *out) noexcept override {
        const std::size_t rows = in_shape[0], columns = out_shape[0];
        for (std::size_t j = 0; j < columns; ++j) {
            double total = 0.0;
            for (std::size_t i = 0; i < rows; ++i)
                total += double(in[i]) * double(placement_[i * columns + j]);
            out[j] = static_cast<float>(total);
        }
    }

private:
    std::vector<float> placement_;
};

class OneHot final : public Node {
public:
    OneHot(const json::Value &spec, const std::string &path, const Shape &shape,
           const BuildContext &context) {
        inner_ = build_node(field(spec, "inner", path), path + ".inner", shape, context);
        const long long classes = integer_field(spec, "n_classes", path);
        expect_shape(inner_->out_shape, {classes}, path + ".inner", "output");
        values_.resize(classes);
        in_shape = shape;
        out_shape = {classes};
    }

    void forward(const float *in, float *out) noexcept override {
        inner_->forward(in, values_.data());
        const int chosen = argmax(values_.data(), values_.size());
        for (std::size_t i = 0; i < values_.size(); ++i)
            out[i] = i == std::size_t(chosen) ? 1.0f : 0.0f;
    }

    bool realtime_safe() const override { return inner_->realtime_safe(); }

private:
    std::unique_ptr<Node> inner_;
    std::vector<float> values_;
};

}  // namespace

std::size_t shape_size(const Shape &shape) {
    std::size_t n = 1;
    for (auto extent : shape) n *= static_cast<std::size_t>(extent);
    return n;
}

std::string shape_text(const Shape &shape) {
    std::string text = "(";
    for (std::size_t i = 0; i < shape.size(); ++i)
        text += (i ? ", " : "") + std::to_string(shape[i]);
    return text + (shape.size() == 1 ? ",)" : ")");
}

ArrayStore::ArrayStore(const json::Value &arrays, const std::string &arrays_path,
                       const std::vector<unsigned char> &bytes, std::string file)
    : bytes_(bytes), file_(std::move(file)) {
    for (const auto &[name, info] : arrays.members(arrays_path)) {
        const std::string path = arrays_path + "." + name;
        Entry entry;
        entry.dtype = info.at("dtype", path).string(path + ".dtype");
        if (entry.dtype != "float32" && entry.dtype != "float64" && entry.dtype != "int64")
            bad(path + ".dtype", "'float32', 'float64' or 'int64' expected, got '" +
                                     entry.dtype + "'");
        for (const auto &extent : info.at("shape", path).array(path + ".shape")) {
            long long n = extent.integer(path + ".shape");
            if (n < 0) bad(path + ".shape", "negative extent");
            entry.shape.push_back(n);
        }
        long long offset = info.at("offset", path).integer(path + ".offset");
        if (offset < 0 || offset % 64 != 0)
            bad(path + ".offset", "a non-negative multiple of 64 expected, got " +
                                      std::to_string(offset));
        entry.offset = static_cast<std::size_t>(offset);
        const std::size_t item = entry.dtype == "float32" ? 4 : 8;
        if (entry.offset + shape_size(entry.shape) * item > bytes_.size())
            bad(path, "reaches past the end of " + file_ + " (" +
                          std::to_string(bytes_.size()) + " bytes)");
        entries_.emplace_back(name, std::move(entry));
    }
}

const ArrayStore::Entry &ArrayStore::entry(const json::Value &ref, const std::string &path,
                                           const Shape &expected, std::string *name) const {
    const json::Value *array = ref.is_object() ? ref.find("array") : nullptr;
    if (array == nullptr || !array->is_string())
        bad(path, "an array reference {\"array\": name} expected");
    *name = array->string(path);
    for (const auto &[key, value] : entries_) {
        if (key != *name) continue;
        if (!expected.empty()) {
            bool same = expected.size() == value.shape.size();
            for (std::size_t i = 0; same && i < expected.size(); ++i)
                same = expected[i] < 0 || expected[i] == value.shape[i];
            if (!same)
                bad(path, "the array '" + *name + "' has shape " + shape_text(value.shape) +
                              ", expected " + shape_text(expected));
        }
        return value;
    }
    bad(path, "the array '" + *name + "' is not in manifest.model.arrays");
}

Shape ArrayStore::shape(const json::Value &ref, const std::string &path) const {
    std::string name;
    return entry(ref, path, {}, &name).shape;
}

std::vector<float> ArrayStore::floats(const json::Value &ref, const std::string &path,
                                      const Shape &expected) const {
    std::string name;
    const Entry &e = entry(ref, path, expected, &name);
    const std::size_t n = shape_size(e.shape);
    std::vector<float> values(n);
    const unsigned char *data = bytes_.data() + e.offset;
    if (e.dtype == "float32") {
        std::memcpy(values.data(), data, n * sizeof(float));
    } else if (e.dtype == "float64") {
        for (std::size_t i = 0; i < n; ++i) {
            double x;
            std::memcpy(&x, data + i * 8, 8);
            values[i] = static_cast<float>(x);
        }
    } else {
        bad(path, "the array '" + name + "' is int64, a float array expected");
    }
    return values;
}

std::vector<std::int64_t> ArrayStore::integers(const json::Value &ref, const std::string &path,
                                               const Shape &expected) const {
    std::string name;
    const Entry &e = entry(ref, path, expected, &name);
    if (e.dtype != "int64") bad(path, "the array '" + name + "' is " + e.dtype + ", int64 expected");
    std::vector<std::int64_t> values(shape_size(e.shape));
    std::memcpy(values.data(), bytes_.data() + e.offset, values.size() * 8);
    return values;
}

std::unique_ptr<Node> build_node(const json::Value &spec, const std::string &path,
                                 const Shape &in_shape, const BuildContext &context) {
    if (!spec.is_object()) bad(path, "a node (an object with \"op\") expected");
    const std::string op = spec.at("op", path).string(path + ".op");
    if (op == "chain") return std::make_unique<Chain>(spec, path, in_shape, context);
    if (op == "mean") return std::make_unique<Mean>(spec, path, in_shape, context);
    if (op == "channel_affine") return std::make_unique<ChannelAffine>(spec, path, in_shape, context);
    if (op == "hydra") return std::make_unique<Hydra>(spec, path, in_shape, context);
    if (op == "signed_sqrt") return std::make_unique<SignedSqrt>(in_shape);
    if (op == "affine") return std::make_unique<Affine>(spec, path, in_shape, context);
    if (op == "linear") return std::make_unique<Linear>(spec, path, in_shape, context);
    if (op == "decision") return std::make_unique<DecisionNode>(spec, path, in_shape);
    if (op == "columns") return std::make_unique<Columns>(spec, path, in_shape, context);
    if (op == "onehot") return std::make_unique<OneHot>(spec, path, in_shape, context);
    if (op == "torchscript") return build_torchscript_node(spec, path, in_shape, context);
    bad(path + ".op", "unknown node '" + op + "' (this runtime knows chain, mean, channel_affine, "
                      "hydra, signed_sqrt, affine, linear, decision, columns, onehot, torchscript)");
}

}  // namespace skcontact
