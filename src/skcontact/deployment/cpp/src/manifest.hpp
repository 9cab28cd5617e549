// Reading manifest.json fields: each accessor names the field's path in its error (a
// json::Error for a missing field or a wrong type, a BundleError for a wrong value).
#pragma once

#include <string>

#include "json.hpp"
#include "skcontact/runtime.hpp"

namespace skcontact::manifest {

[[noreturn]] inline void invalid(const std::string &path, const std::string &message) {
    throw BundleError("manifest.json: " + path + ": " + message);
}

inline const json::Value &at(const json::Value &value, const char *key, const std::string &path) {
    return value.at(key, path);
}
inline long long integer(const json::Value &v, const char *key, const std::string &path) {
    return v.at(key, path).integer(path + "." + key);
}
inline int small_integer(const json::Value &v, const char *key, const std::string &path) {
    const long long value = integer(v, key, path);
    if (value < -1000000000LL || value > 1000000000LL)
        invalid(path + "." + key, "an integer of magnitude below 1e9 expected");
    return static_cast<int>(value);
}
inline double number(const json::Value &v, const char *key, const std::string &path) {
    return v.at(key, path).number(path + "." + key);
}
inline std::string string(const json::Value &v, const char *key, const std::string &path) {
    return v.at(key, path).string(path + "." + key);
}
inline bool boolean(const json::Value &v, const char *key, const std::string &path) {
    return v.at(key, path).boolean(path + "." + key);
}

}  // namespace skcontact::manifest
