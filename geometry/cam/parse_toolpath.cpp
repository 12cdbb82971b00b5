// The verifier's own readers of the toolpath languages (verify.h): RML-1 and G-code text as the
// moves a machine makes. They share no code with the writers (post.cpp).
#include "appfab/cam/parse_toolpath.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "appfab/core/error.h"
#include "toolpath_internal.h"

namespace appfab::cam {
namespace {

[[noreturn]] void bad(const std::string& what, int line, const std::string& why) {
  throw Error(ErrorCode::kFormat, what + ":" + std::to_string(line) + ": " + why);
}

}  // namespace

double parse_toolpath_number(const std::string& s, const std::string& what, int line) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size() || !std::isfinite(v)) bad(what, line, "bad number '" + s + "'");
  return v;
}

// ---------------------------------------------------------------------------------------------
// G-code (RS-274 subset).
std::vector<ParsedMove> parse_gcode_text(const std::string& text, const std::string& what, ProgramEnd* end) {
  std::vector<ParsedMove> out;
  std::istringstream in(text);
  std::string raw;
  int line = 0, motion = -1;
  bool absolute = true, ended = false;
  double scale = 1.0;  // G21 mm; G20 inch
  double x = 0, y = 0, z = 0, feed = 0, rpm = 0;
  bool spindle = false;
  int starts = 0, end_line = 0, last_line = 0;
  while (std::getline(in, raw)) {
    ++line;
    std::string s;
    int depth = 0;
    for (char c : raw) {
      if (c == '(')
        ++depth;
      else if (c == ')')
        depth = std::max(0, depth - 1);
      else if (c == ';' && depth == 0)
        break;
      else if (depth == 0 && !std::isspace(static_cast<unsigned char>(c)))
        s += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    }
    if (s.empty() || s == "%") continue;
    if (ended) bad(what, line, "code after the program end (M2/M30)");
    last_line = line;
    std::map<char, double> words;
    std::vector<int> gs, ms;
    std::size_t k = 0;
    if (s[0] == 'N') {  // line number
      ++k;
      while (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) ++k;
    }
    while (k < s.size()) {
      const char letter = s[k++];
      if (!std::isalpha(static_cast<unsigned char>(letter)))
        bad(what, line, std::string("unexpected '") + letter + "'");
      std::size_t e = k;
      while (e < s.size() &&
             (std::isdigit(static_cast<unsigned char>(s[e])) || s[e] == '.' || s[e] == '-' || s[e] == '+'))
        ++e;
      const double v = parse_toolpath_number(s.substr(k, e - k), what, line);
      k = e;
      if (letter == 'G')
        gs.push_back(static_cast<int>(std::lround(v * 10)));
      else if (letter == 'M')
        ms.push_back(static_cast<int>(std::lround(v)));
      else if (std::string("XYZFS").find(letter) != std::string::npos) {
        if (words.count(letter)) bad(what, line, std::string("word ") + letter + " twice");
        words[letter] = v;
      } else
        bad(what, line, std::string("unsupported word '") + letter + "'");
    }
    for (int g : gs) {
      switch (g) {
        case 0: motion = 0; break;
        case 10: motion = 1; break;
        case 200: scale = 25.4; break;
        case 210: scale = 1.0; break;
        case 900: absolute = true; break;
        case 910: absolute = false; break;
        case 170:
        case 940:
        case 400:
        case 490:
        case 800: break;  // plane XY, feed per minute, no comp
        default: bad(what, line, "unsupported G" + detail::fmt(g / 10.0));
      }
    }
    if (words.count('F')) {
      feed = words['F'] * scale / 60.0;
      if (feed <= 0) bad(what, line, "F must be > 0");
    }
    if (words.count('S')) rpm = words['S'];
    for (int m : ms) {
      switch (m) {
        case 3:
        case 4:
          if (!spindle) ++starts;
          spindle = true;
          break;
        case 5: spindle = false; break;
        case 2:
        case 30:
          ended = true;
          end_line = line;
          spindle = false;  // RS-274: the program end stops the spindle
          break;
        case 6:
        case 7:
        case 8:
        case 9: break;  // tool change (one tool per file), coolant
        default: bad(what, line, "unsupported M" + std::to_string(m));
      }
    }
    const bool has_axis = words.count('X') || words.count('Y') || words.count('Z');
    if (!has_axis) continue;
    if (motion < 0) bad(what, line, "axis words before any G0/G1");
    auto axis = [&](char a, double cur) {
      if (!words.count(a)) return cur;
      return absolute ? words[a] * scale : cur + words[a] * scale;
    };
    x = axis('X', x), y = axis('Y', y), z = axis('Z', z);
    if (motion == 1 && feed <= 0) bad(what, line, "G1 without a feed (F)");
    out.push_back(
        {motion == 0, x, y, z, motion == 0 ? 0.0 : feed, rpm, spindle, line, std::max(0, starts - 1)});
  }
  if (end) *end = {ended, end_line, spindle, starts, last_line};
  return out;
}

// ---------------------------------------------------------------------------------------------
// RML-1 (Roland RML-1 Programming Guideline: commands separated by ';' or the next command,
// parameters separated by ',', coordinates in 1/100 mm).
std::vector<ParsedMove> parse_rml_text(const std::string& text, const std::string& what, ProgramEnd* end) {
  std::vector<ParsedMove> out;
  std::size_t k = 0;
  int line = 1;
  double x = 0, y = 0, z = 0, v = 0, rpm = 0;
  bool absolute = true, spindle = false, spindle_armed = false;
  int starts = 0;
  const double unit = 0.01;
  auto skip = [&] {
    while (k < text.size() && (static_cast<unsigned char>(text[k]) <= 0x20 || text[k] == ';')) {
      if (text[k] == '\n') ++line;
      ++k;
    }
  };
  auto params = [&] {
    std::vector<double> p;
    while (true) {
      while (k < text.size() && (text[k] == ' ' || text[k] == '\t')) ++k;
      std::size_t e = k;
      while (e < text.size() && (std::isdigit(static_cast<unsigned char>(text[e])) || text[e] == '.' ||
                                 text[e] == '-' || text[e] == '+'))
        ++e;
      if (e == k) break;
      p.push_back(parse_toolpath_number(text.substr(k, e - k), what, line));
      k = e;
      if (k < text.size() && text[k] == ',')
        ++k;
      else
        break;
    }
    return p;
  };
  auto move_to = [&](double nx, double ny, double nz) {
    if (v <= 0) bad(what, line, "move before any speed (V)");
    if (absolute)
      x = nx, y = ny, z = nz;
    else
      x += nx, y += ny, z += nz;
    if (spindle_armed && !spindle) spindle = true, ++starts;
    out.push_back({false, x, y, z, v, rpm, spindle, line, std::max(0, starts - 1)});
  };
  int last_line = 0;
  while (true) {
    skip();
    if (k >= text.size()) break;
    last_line = line;
    std::string cmd;
    if (text[k] == '^') {
      ++k;
      if (k + 2 > text.size()) bad(what, line, "truncated ^ command");
      cmd.assign(1, '^');
      cmd.append(text, k, 2);
      k += 2;
    } else if (text[k] == '!') {
      ++k;
      if (k + 2 > text.size()) bad(what, line, "truncated ! command");
      cmd.assign(1, '!');
      cmd.append(text, k, 2);
      k += 2;
    } else {
      cmd = text.substr(k, 1);
      ++k;
    }
    std::transform(cmd.begin(), cmd.end(), cmd.begin(),
                   [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
    const auto p = params();
    if (cmd == "^IN") {
      absolute = true, spindle = false, spindle_armed = false;
    } else if (cmd == "^PA") {
      absolute = true;
    } else if (cmd == "^PR") {
      absolute = false;
    } else if (cmd == "V") {
      if (p.size() != 1 || p[0] <= 0) bad(what, line, "V needs one speed > 0 (mm/s)");
      v = p[0];
    } else if (cmd == "!RC") {
      if (p.size() != 1) bad(what, line, "!RC needs one parameter");
      rpm = p[0];
    } else if (cmd == "!MC") {
      if (p.size() != 1) bad(what, line, "!MC needs one parameter");
      spindle_armed = p[0] != 0;  // the motor starts with the next move
      if (!spindle_armed) spindle = false;
    } else if (cmd == "Z") {
      if (p.empty() || p.size() % 3 != 0) bad(what, line, "Z needs x,y,z triples");
      for (std::size_t q = 0; q < p.size(); q += 3) move_to(p[q] * unit, p[q + 1] * unit, p[q + 2] * unit);
    } else if (cmd == "!ZM") {
      if (p.size() != 1) bad(what, line, "!ZM needs one parameter");
      move_to(absolute ? x : 0, absolute ? y : 0, p[0] * unit);
    } else {
      bad(what, line, "unsupported RML-1 command '" + cmd + "'");
    }
  }
  if (end) *end = {false, 0, spindle || spindle_armed, starts, last_line};
  return out;
}

}  // namespace appfab::cam
