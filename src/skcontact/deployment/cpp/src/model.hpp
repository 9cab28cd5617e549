// The window model of a bundle as a graph of nodes (docs/bundle-schema.md, "Model graph
// nodes"). Every node maps a float32 array to a float32 array; all buffers are allocated
// when the graph is built, forward() allocates nothing (native nodes).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "json.hpp"

namespace skcontact {

using Shape = std::vector<long long>;

std::size_t shape_size(const Shape &shape);
std::string shape_text(const Shape &shape);

// weights.bin and a model's arrays table (manifest.model.arrays, or an exit's): arrays by
// name, converted on request. Keeps a reference to bytes (construction time only).
class ArrayStore {
public:
    ArrayStore(const json::Value &arrays, const std::string &arrays_path,
               const std::vector<unsigned char> &bytes, std::string file);
    // The array an {"array": name} reference names, as float / int64 values (C order);
    // `expected` (when not empty) is checked, -1 matching any extent. Throws BundleError.
    std::vector<float> floats(const json::Value &ref, const std::string &path,
                              const Shape &expected = {}) const;
    std::vector<std::int64_t> integers(const json::Value &ref, const std::string &path,
                                       const Shape &expected = {}) const;
    Shape shape(const json::Value &ref, const std::string &path) const;

private:
    struct Entry {
        std::string dtype;
        Shape shape;
        std::size_t offset;
    };
    const Entry &entry(const json::Value &ref, const std::string &path, const Shape &expected,
                       std::string *name) const;
    std::vector<std::pair<std::string, Entry>> entries_;
    const std::vector<unsigned char> &bytes_;
    std::string file_;
};

class Node {
public:
    virtual ~Node() = default;
    // in: in_shape values, out: out_shape values (distinct buffers).
    virtual void forward(const float *in, float *out) noexcept = 0;
    virtual bool realtime_safe() const { return true; }
    Shape in_shape, out_shape;
};

struct BuildContext {
    const ArrayStore &arrays;
    std::string bundle_dir;
    int torch_threads;
};

// A node of the graph (and its children) for input of in_shape. Throws BundleError naming
// `path` (e.g. "model.graph.steps[2]").
std::unique_ptr<Node> build_node(const json::Value &spec, const std::string &path,
                                 const Shape &in_shape, const BuildContext &context);

// A "torchscript" node: in torchscript.cpp with libtorch, else a BundleError saying so.
std::unique_ptr<Node> build_torchscript_node(const json::Value &spec, const std::string &path,
                                             const Shape &in_shape, const BuildContext &context);

}  // namespace skcontact
