// "torchscript" nodes through libtorch (a runtime built with SKCONTACT_WITH_TORCH).
#include <ATen/Parallel.h>
#include <torch/script.h>

#include <cmath>
#include <limits>

#include "model.hpp"
#include "skcontact/runtime.hpp"

namespace skcontact {

namespace {

Shape read_shape(const json::Value &spec, const char *key, const std::string &path) {
    Shape shape;
    for (const auto &extent : spec.at(key, path).array(path + "." + key))
        shape.push_back(extent.integer(path + "." + key));
    return shape;
}

// drops a leading batch extent of 1, so that (1, C, T) and (C, T) both describe one window
Shape without_batch(const Shape &shape, std::size_t rank) {
    if (shape.size() == rank + 1 && shape[0] == 1) return Shape(shape.begin() + 1, shape.end());
    return shape;
}

class TorchScriptNode final : public Node {
public:
    TorchScriptNode(const json::Value &spec, const std::string &path, const Shape &shape,
                    const BuildContext &context) {
        const std::string file = spec.at("file", path).string(path + ".file");
        const Shape input = read_shape(spec, "input", path);
        const Shape output = read_shape(spec, "output", path);
        if (without_batch(input, shape.size()) != shape)
            throw BundleError(path + ".input: " + shape_text(input) + " does not take the node's input " +
                              shape_text(shape));
        torch_input_ = std::vector<int64_t>(input.begin(), input.end());
        if (torch_input_.size() == shape.size()) torch_input_.insert(torch_input_.begin(), 1);
        try {
            module_ = torch::jit::load(context.bundle_dir + "/" + file, torch::kCPU);
        } catch (const std::exception &error) {
            throw BundleError(path + ": cannot load " + context.bundle_dir + "/" + file + ": " +
                              error.what());
        }
        module_.eval();
        if (context.torch_threads > 0) at::set_num_threads(context.torch_threads);
        in_shape = shape;
        out_shape = output.size() >= 2 && output[0] == 1 ? Shape(output.begin() + 1, output.end())
                                                         : output;
        count_ = shape_size(out_shape);
    }

    // libtorch allocates; an exception makes the output NaN (the stream then abstains with
    // "model output not finite") instead of escaping the noexcept update
    void forward(const float *in, float *out) noexcept override {
        try {
            c10::InferenceMode guard;
            auto x = torch::from_blob(const_cast<float *>(in), torch_input_, torch::kFloat32);
            at::Tensor y = module_.forward({x}).toTensor().to(torch::kFloat32).contiguous();
            if (static_cast<std::size_t>(y.numel()) != count_) throw std::runtime_error("shape");
            const float *values = y.data_ptr<float>();
            for (std::size_t i = 0; i < count_; ++i) out[i] = values[i];
        } catch (...) {
            for (std::size_t i = 0; i < count_; ++i) out[i] = std::numeric_limits<float>::quiet_NaN();
        }
    }

    bool realtime_safe() const override { return false; }

private:
    torch::jit::script::Module module_;
    std::vector<int64_t> torch_input_;
    std::size_t count_ = 0;
};

}  // namespace

std::unique_ptr<Node> build_torchscript_node(const json::Value &spec, const std::string &path,
                                             const Shape &in_shape, const BuildContext &context) {
    return std::make_unique<TorchScriptNode>(spec, path, in_shape, context);
}

}  // namespace skcontact
