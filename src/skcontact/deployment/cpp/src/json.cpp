#include "json.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>

namespace skcontact::json {

const char *type_name(Value::Type type) {
    switch (type) {
        case Value::Type::Null: return "null";
        case Value::Type::Bool: return "a boolean";
        case Value::Type::Number: return "a number";
        case Value::Type::String: return "a string";
        case Value::Type::Array: return "an array";
        case Value::Type::Object: return "an object";
    }
    return "?";
}

namespace {
[[noreturn]] void mismatch(const std::string &path, const char *expected, Value::Type got) {
    throw Error(path + ": expected " + expected + ", got " + type_name(got));
}
}  // namespace

double Value::number(const std::string &path) const {
    if (type_ != Type::Number) mismatch(path, "a number", type_);
    return number_;
}

long long Value::integer(const std::string &path) const {
    if (type_ != Type::Number) mismatch(path, "an integer", type_);
    if (!(std::floor(number_) == number_) || std::fabs(number_) > 9007199254740992.0)
        throw Error(path + ": expected an integer, got " + std::to_string(number_));
    return static_cast<long long>(number_);
}

bool Value::boolean(const std::string &path) const {
    if (type_ != Type::Bool) mismatch(path, "a boolean", type_);
    return bool_;
}

const std::string &Value::string(const std::string &path) const {
    if (type_ != Type::String) mismatch(path, "a string", type_);
    return string_;
}

const std::vector<Value> &Value::array(const std::string &path) const {
    if (type_ != Type::Array) mismatch(path, "an array", type_);
    return items_;
}

const std::vector<std::pair<std::string, Value>> &Value::members(const std::string &path) const {
    if (type_ != Type::Object) mismatch(path, "an object", type_);
    return members_;
}

const Value *Value::find(const std::string &key) const {
    for (const auto &member : members_)
        if (member.first == key) return &member.second;
    return nullptr;
}

const Value &Value::at(const std::string &key, const std::string &path) const {
    if (type_ != Type::Object) mismatch(path, "an object", type_);
    const Value *value = find(key);
    if (value == nullptr) throw Error(path + ": the field \"" + key + "\" is missing");
    return *value;
}

class Parser {
public:
    explicit Parser(const std::string &text) : text_(text) {}

    Value document() {
        Value value = parse_value(0);
        skip_space();
        if (pos_ != text_.size()) fail("text after the JSON value");
        return value;
    }

private:
    const std::string &text_;
    std::size_t pos_ = 0;

    [[noreturn]] void fail(const std::string &what) const {
        throw Error("invalid JSON at byte " + std::to_string(pos_) + ": " + what);
    }

    void skip_space() {
        while (pos_ < text_.size() &&
               (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' ||
                text_[pos_] == '\r'))
            ++pos_;
    }

    bool take(const char *word) {
        std::size_t n = 0;
        while (word[n] != '\0') ++n;
        if (text_.compare(pos_, n, word) != 0) return false;
        pos_ += n;
        return true;
    }

    Value parse_value(int depth) {
        if (depth > 200) fail("nesting deeper than 200");
        skip_space();
        if (pos_ >= text_.size()) fail("unexpected end");
        Value value;
        char c = text_[pos_];
        if (c == '{') {
            value.type_ = Value::Type::Object;
            ++pos_;
            skip_space();
            if (pos_ < text_.size() && text_[pos_] == '}') {
                ++pos_;
                return value;
            }
            for (;;) {
                skip_space();
                if (pos_ >= text_.size() || text_[pos_] != '"') fail("expected a member name");
                std::string key = parse_string();
                skip_space();
                if (pos_ >= text_.size() || text_[pos_] != ':') fail("expected ':'");
                ++pos_;
                value.members_.emplace_back(std::move(key), parse_value(depth + 1));
                skip_space();
                if (pos_ < text_.size() && text_[pos_] == ',') {
                    ++pos_;
                    continue;
                }
                if (pos_ < text_.size() && text_[pos_] == '}') {
                    ++pos_;
                    return value;
                }
                fail("expected ',' or '}'");
            }
        }
        if (c == '[') {
            value.type_ = Value::Type::Array;
            ++pos_;
            skip_space();
            if (pos_ < text_.size() && text_[pos_] == ']') {
                ++pos_;
                return value;
            }
            for (;;) {
                value.items_.push_back(parse_value(depth + 1));
                skip_space();
                if (pos_ < text_.size() && text_[pos_] == ',') {
                    ++pos_;
                    continue;
                }
                if (pos_ < text_.size() && text_[pos_] == ']') {
                    ++pos_;
                    return value;
                }
                fail("expected ',' or ']'");
            }
        }
        if (c == '"') {
            value.type_ = Value::Type::String;
            value.string_ = parse_string();
            return value;
        }
        if (take("true")) {
            value.type_ = Value::Type::Bool;
            value.bool_ = true;
            return value;
        }
        if (take("false")) {
            value.type_ = Value::Type::Bool;
            return value;
        }
        if (take("null")) return value;
        // Python's json module writes NaN / Infinity for non-finite floats
        if (take("NaN")) return number_value(std::nan(""));
        if (take("Infinity")) return number_value(HUGE_VAL);
        if (take("-Infinity")) return number_value(-HUGE_VAL);
        return parse_number();
    }

    static Value number_value(double x) {
        Value value;
        value.type_ = Value::Type::Number;
        value.number_ = x;
        return value;
    }

    Value parse_number() {
        std::size_t start = pos_;
        if (pos_ < text_.size() && text_[pos_] == '-') ++pos_;
        auto digits = [&] {
            std::size_t first = pos_;
            while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
            return pos_ > first;
        };
        if (!digits()) fail("expected a value");
        if (pos_ < text_.size() && text_[pos_] == '.') {
            ++pos_;
            if (!digits()) fail("expected digits after '.'");
        }
        if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
            ++pos_;
            if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
            if (!digits()) fail("expected an exponent");
        }
        double x = 0.0;
        auto result = std::from_chars(text_.data() + start, text_.data() + pos_, x);
        if (result.ec == std::errc::result_out_of_range)
            x = text_[start] == '-' ? -HUGE_VAL : HUGE_VAL;  // only huge magnitudes reach here
        else if (result.ec != std::errc() || result.ptr != text_.data() + pos_)
            fail("bad number");
        return number_value(x);
    }

    unsigned hex4() {
        if (pos_ + 4 > text_.size()) fail("short \\u escape");
        unsigned code = 0;
        for (int i = 0; i < 4; ++i) {
            char h = text_[pos_++];
            code <<= 4;
            if (h >= '0' && h <= '9') code |= unsigned(h - '0');
            else if (h >= 'a' && h <= 'f') code |= unsigned(h - 'a' + 10);
            else if (h >= 'A' && h <= 'F') code |= unsigned(h - 'A' + 10);
            else fail("bad \\u escape");
        }
        return code;
    }

    static void append_utf8(std::string &out, std::uint32_t code) {
        if (code < 0x80) {
            out += char(code);
        } else if (code < 0x800) {
            out += char(0xC0 | (code >> 6));
            out += char(0x80 | (code & 0x3F));
        } else if (code < 0x10000) {
            out += char(0xE0 | (code >> 12));
            out += char(0x80 | ((code >> 6) & 0x3F));
            out += char(0x80 | (code & 0x3F));
        } else {
            out += char(0xF0 | (code >> 18));
            out += char(0x80 | ((code >> 12) & 0x3F));
            out += char(0x80 | ((code >> 6) & 0x3F));
            out += char(0x80 | (code & 0x3F));
        }
    }

    std::string parse_string() {
        ++pos_;  // the opening quote
        std::string out;
        for (;;) {
            if (pos_ >= text_.size()) fail("unterminated string");
            char c = text_[pos_++];
            if (c == '"') return out;
            if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
            if (c != '\\') {
                out += c;
                continue;
            }
            if (pos_ >= text_.size()) fail("unterminated escape");
            char e = text_[pos_++];
            switch (e) {
                case '"': out += '"'; break;
                case '\\': out += '\\'; break;
                case '/': out += '/'; break;
                case 'b': out += '\b'; break;
                case 'f': out += '\f'; break;
                case 'n': out += '\n'; break;
                case 'r': out += '\r'; break;
                case 't': out += '\t'; break;
                case 'u': {
                    std::uint32_t code = hex4();
                    if (code >= 0xD800 && code < 0xDC00) {  // a surrogate pair
                        if (!take("\\u")) fail("lone high surrogate");
                        std::uint32_t low = hex4();
                        if (low < 0xDC00 || low >= 0xE000) fail("bad low surrogate");
                        code = 0x10000 + ((code - 0xD800) << 10) + (low - 0xDC00);
                    } else if (code >= 0xDC00 && code < 0xE000) {
                        fail("lone low surrogate");
                    }
                    append_utf8(out, code);
                    break;
                }
                default: fail(std::string("bad escape \\") + e);
            }
        }
    }
};

Value Value::parse(const std::string &text) { return Parser(text).document(); }

}  // namespace skcontact::json
