// Built without libtorch: a bundle with a "torchscript" node cannot be loaded.
#include "model.hpp"
#include "skcontact/runtime.hpp"

namespace skcontact {

std::unique_ptr<Node> build_torchscript_node(const json::Value &, const std::string &path,
                                             const Shape &, const BuildContext &) {
    throw BundleError(
        path + ": the bundle's model has a \"torchscript\" node (a model the native runtime does "
               "not compute), and this skcontact runtime was built without libtorch; configure "
               "it again with -DSKCONTACT_WITH_TORCH=ON and Torch found (CMAKE_PREFIX_PATH="
               "$(python -c 'import torch.utils; print(torch.utils.cmake_prefix_path)'))");
}

}  // namespace skcontact
