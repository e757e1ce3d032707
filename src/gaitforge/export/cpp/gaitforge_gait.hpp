// gaitforge_gait.hpp — read and evaluate a gaitforge spline file (`gaitforge export --format json`).
//
// Header-only, C++17, standard library only. Drop it into an agent and:
//
//     #include "gaitforge_gait.hpp"
//     gaitforge::Gait gait = gaitforge::Gait::load("gait_splines.json");
//     double knee = gait.track("LKneePitch").value(t);          // rad
//     double knee_rate = gait.track("LKneePitch").value(t, 1);  // rad/s
//     for (const auto& name : gait.joints()) { ... }            // the 12 leg joints, in order
//
// Each track is a piecewise cubic in scipy's PPoly form: knots x[0] < ... < x[m] and
// coefficients c (4 rows, m columns); on x[i] <= t < x[i+1], with s = t - x[i],
//
//     y(t) = c[0][i] s^3 + c[1][i] s^2 + c[2][i] s + c[3][i].
//
// Outside [x[0], x[m]] a track holds its end value (derivatives 0): the robot stands before
// and after the walk. Numbers are parsed with std::from_chars (locale-independent and exact
// for the shortest round-trip decimals Python writes), so values agree with gaitforge's
// Python evaluation to rounding (about 1e-15).
//
// Errors (a missing file, malformed JSON, a track with inconsistent sizes, an unknown
// track name) throw gaitforge::GaitError with a one-line message.

#ifndef GAITFORGE_GAIT_HPP
#define GAITFORGE_GAIT_HPP

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace gaitforge {

class GaitError : public std::runtime_error {
 public:
  explicit GaitError(const std::string& what) : std::runtime_error("gaitforge: " + what) {}
};

// ----------------------------------------------------------------------------------------------
// A minimal JSON value and parser (objects, arrays, strings, numbers, true/false/null).
// ----------------------------------------------------------------------------------------------
namespace json {

struct Value {
  enum class Type { Null, Bool, Number, String, Array, Object };
  Type type = Type::Null;
  bool boolean = false;
  double number = 0.0;
  std::string string;
  std::vector<Value> array;
  std::vector<std::pair<std::string, Value>> object;

  const Value* find(const std::string& key) const {
    for (const auto& kv : object)
      if (kv.first == key) return &kv.second;
    return nullptr;
  }
  const Value& at(const std::string& key) const {
    const Value* v = find(key);
    if (!v) throw GaitError("missing key \"" + key + "\"");
    return *v;
  }
};

class Parser {
 public:
  explicit Parser(const std::string& text) : s_(text) {}

  Value parse() {
    Value v = value();
    skip();
    if (i_ != s_.size()) fail("trailing characters");
    return v;
  }

 private:
  const std::string& s_;
  std::size_t i_ = 0;

  [[noreturn]] void fail(const std::string& what) const {
    throw GaitError("JSON: " + what + " at offset " + std::to_string(i_));
  }
  void skip() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
  }
  char peek() {
    skip();
    if (i_ >= s_.size()) fail("unexpected end");
    return s_[i_];
  }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++i_;
  }
  bool literal(const char* word) {
    std::size_t n = std::char_traits<char>::length(word);
    if (s_.compare(i_, n, word) == 0) {
      i_ += n;
      return true;
    }
    return false;
  }

  Value value() {
    char c = peek();
    Value v;
    if (c == '{') {
      v.type = Value::Type::Object;
      ++i_;
      if (peek() == '}') {
        ++i_;
        return v;
      }
      for (;;) {
        if (peek() != '"') fail("expected a key");
        std::string key = str();
        expect(':');
        v.object.emplace_back(std::move(key), value());
        char d = peek();
        ++i_;
        if (d == '}') break;
        if (d != ',') fail("expected ',' or '}'");
      }
    } else if (c == '[') {
      v.type = Value::Type::Array;
      ++i_;
      if (peek() == ']') {
        ++i_;
        return v;
      }
      for (;;) {
        v.array.push_back(value());
        char d = peek();
        ++i_;
        if (d == ']') break;
        if (d != ',') fail("expected ',' or ']'");
      }
    } else if (c == '"') {
      v.type = Value::Type::String;
      v.string = str();
    } else if (literal("true")) {
      v.type = Value::Type::Bool;
      v.boolean = true;
    } else if (literal("false")) {
      v.type = Value::Type::Bool;
    } else if (literal("null")) {
      v.type = Value::Type::Null;
    } else {
      v.type = Value::Type::Number;
      v.number = num();
    }
    return v;
  }

  double num() {
    const char* first = s_.data() + i_;
    const char* last = s_.data() + s_.size();
    if (first < last && *first == '+') fail("bad number");
    double out = 0.0;
    auto result = std::from_chars(first, last, out);
    if (result.ec != std::errc()) fail("bad number");
    i_ += static_cast<std::size_t>(result.ptr - first);
    return out;
  }

  static void utf8(std::string& out, unsigned code) {
    if (code < 0x80) {
      out += static_cast<char>(code);
    } else if (code < 0x800) {
      out += static_cast<char>(0xC0 | (code >> 6));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else {
      out += static_cast<char>(0xE0 | (code >> 12));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    }
  }

  std::string str() {
    expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i_ >= s_.size()) fail("bad escape");
      char e = s_[i_++];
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
          if (i_ + 4 > s_.size()) fail("bad \\u escape");
          unsigned code = 0;
          auto r = std::from_chars(s_.data() + i_, s_.data() + i_ + 4, code, 16);
          if (r.ec != std::errc() || r.ptr != s_.data() + i_ + 4) fail("bad \\u escape");
          i_ += 4;
          utf8(out, code);  // surrogate pairs are not combined: names in gaitforge files are ASCII
          break;
        }
        default: fail("bad escape");
      }
    }
    if (i_ >= s_.size()) fail("unterminated string");
    ++i_;
    return out;
  }
};

inline Value parse(const std::string& text) { return Parser(text).parse(); }

}  // namespace json

// ----------------------------------------------------------------------------------------------
// Tracks and the gait
// ----------------------------------------------------------------------------------------------

// One piecewise cubic: knots x (m+1) and coefficients c[row][piece] (4 x m), scipy's PPoly.
struct Track {
  std::string name;
  std::string kind;  // "cartesian" or "joint"
  std::string unit;  // "m" or "rad"
  std::vector<double> x;
  std::vector<std::vector<double>> c;

  double start() const { return x.front(); }
  double end() const { return x.back(); }

  // The track (nu = 0) or its nu-th time derivative (1: velocity, 2: acceleration, 3) at t.
  double value(double t, int nu = 0) const {
    if (nu < 0 || nu > 3) throw GaitError("derivative order must be 0..3, got " + std::to_string(nu));
    if (t < x.front() || t > x.back()) {
      if (nu > 0) return 0.0;
      t = t < x.front() ? x.front() : x.back();
    }
    // the piece i with x[i] <= t < x[i+1]; the last piece also holds t == x[m]
    std::size_t m = x.size() - 1;
    std::size_t i = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), t) - x.begin());
    i = i == 0 ? 0 : i - 1;
    if (i >= m) i = m - 1;
    const double s = t - x[i];
    const double a = c[0][i], b = c[1][i], cc = c[2][i], d = c[3][i];
    switch (nu) {
      case 0: return ((a * s + b) * s + cc) * s + d;
      case 1: return (3.0 * a * s + 2.0 * b) * s + cc;
      case 2: return 6.0 * a * s + 2.0 * b;
      default: return 6.0 * a;
    }
  }
};

class Gait {
 public:
  // Read a spline file; throws GaitError naming what is wrong.
  static Gait load(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw GaitError("cannot open " + path);
    std::stringstream buffer;
    buffer << in.rdbuf();
    return parse(buffer.str(), path);
  }

  static Gait parse(const std::string& text, const std::string& where = "spline file") {
    json::Value doc = json::parse(text);
    if (doc.type != json::Value::Type::Object) throw GaitError(where + ": not a JSON object");
    const json::Value* format = doc.find("format");
    if (!format || format->string != "gaitforge.splines")
      throw GaitError(where + ": not a gaitforge spline file (format \"gaitforge.splines\")");
    Gait gait;
    gait.version_ = static_cast<int>(doc.at("version").number);
    if (gait.version_ != 1) throw GaitError(where + ": unsupported version " + std::to_string(gait.version_));
    gait.robot_ = doc.at("robot").string;
    gait.duration_ = doc.at("duration_s").number;
    for (const auto& j : doc.at("joints").array) gait.joints_.push_back(j.string);
    for (const auto& t : doc.at("tracks").array) {
      Track track;
      track.name = t.at("name").string;
      track.kind = t.at("kind").string;
      track.unit = t.at("unit").string;
      for (const auto& v : t.at("x").array) track.x.push_back(v.number);
      for (const auto& row : t.at("c").array) {
        std::vector<double> r;
        for (const auto& v : row.array) r.push_back(v.number);
        track.c.push_back(std::move(r));
      }
      if (track.x.size() < 2) throw GaitError(where + ": track " + track.name + " has fewer than 2 knots");
      if (track.c.size() != 4) throw GaitError(where + ": track " + track.name + " needs 4 coefficient rows");
      for (const auto& row : track.c)
        if (row.size() != track.x.size() - 1)
          throw GaitError(where + ": track " + track.name + " has " + std::to_string(row.size()) +
                          " coefficients per row for " + std::to_string(track.x.size() - 1) + " pieces");
      for (std::size_t k = 1; k < track.x.size(); ++k)
        if (!(track.x[k] > track.x[k - 1])) throw GaitError(where + ": track " + track.name + " knots not increasing");
      gait.index_[track.name] = gait.tracks_.size();
      gait.tracks_.push_back(std::move(track));
    }
    return gait;
  }

  const Track& track(const std::string& name) const {
    auto it = index_.find(name);
    if (it == index_.end()) throw GaitError("no track \"" + name + "\"");
    return tracks_[it->second];
  }
  bool has(const std::string& name) const { return index_.count(name) > 0; }

  const std::vector<Track>& tracks() const { return tracks_; }
  const std::vector<std::string>& joints() const { return joints_; }  // leg joints, in order
  const std::string& robot() const { return robot_; }
  double duration() const { return duration_; }  // s, from standing to rest after the stop
  int version() const { return version_; }

  // All leg joint angles (or their derivatives) at t, in joints() order.
  std::vector<double> joint_angles(double t, int nu = 0) const {
    std::vector<double> out;
    out.reserve(joints_.size());
    for (const auto& name : joints_) out.push_back(track(name).value(t, nu));
    return out;
  }

 private:
  int version_ = 0;
  std::string robot_;
  double duration_ = 0.0;
  std::vector<std::string> joints_;
  std::vector<Track> tracks_;
  std::map<std::string, std::size_t> index_;
};

}  // namespace gaitforge

#endif  // GAITFORGE_GAIT_HPP
