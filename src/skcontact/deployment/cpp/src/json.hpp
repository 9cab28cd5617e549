// A small JSON reader for the bundle manifest (construction time only: it allocates).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace skcontact::json {

class Value {
public:
    enum class Type { Null, Bool, Number, String, Array, Object };

    Type type() const { return type_; }
    bool is_null() const { return type_ == Type::Null; }
    bool is_number() const { return type_ == Type::Number; }
    bool is_string() const { return type_ == Type::String; }
    bool is_array() const { return type_ == Type::Array; }
    bool is_object() const { return type_ == Type::Object; }
    bool is_bool() const { return type_ == Type::Bool; }

    // Accessors throw json::Error naming `path` (e.g. "manifest.vote.kind") on a type mismatch.
    double number(const std::string &path) const;
    long long integer(const std::string &path) const;  // a number with no fraction
    bool boolean(const std::string &path) const;
    const std::string &string(const std::string &path) const;
    const std::vector<Value> &array(const std::string &path) const;
    const std::vector<std::pair<std::string, Value>> &members(const std::string &path) const;
    // A member of an object; missing members throw unless optional (then nullptr).
    const Value &at(const std::string &key, const std::string &path) const;
    const Value *find(const std::string &key) const;

    static Value parse(const std::string &text);  // throws json::Error with the offset

private:
    friend class Parser;
    Type type_ = Type::Null;
    bool bool_ = false;
    double number_ = 0.0;
    std::string string_;
    std::vector<Value> items_;
    std::vector<std::pair<std::string, Value>> members_;
};

struct Error : std::exception {
    explicit Error(std::string message) : message(std::move(message)) {}
    const char *what() const noexcept override { return message.c_str(); }
    std::string message;
};

const char *type_name(Value::Type type);

}  // namespace skcontact::json
