// The verifier's parsers of the toolpath languages: RML-1 and G-code text as the moves a machine
// makes, independent of the writers (post.h).
//
// Contract
//   parse_gcode_text: an RS-274 subset: G0 G1 G20 G21 G90 G91 (G17 G94 G40 G49 G80 accepted), M3 M4
//   M5 M2 M30 (M6-M9 accepted), S F X Y Z, an optional N line number, comments in () and after ';',
//   blank lines and '%'. Coordinates in mm (inches after G20), F in mm/min (returned in mm/s).
//   parse_rml_text: RML-1 (Roland RML-1 Programming Guideline): commands separated by ';' or the
//   next command, parameters by ','; ^IN ^PA ^PR V !RC !MC Z !ZM; coordinates in 0.01 mm. Every
//   RML-1 move is a feed move at the last V speed (the verifier tells rapids by their speed).
//   Moves are in the file's frame. `end` (when given) says how the file ends (ProgramEnd).
//   parse_toolpath_number(text, what, line): one whole finite number.
//   Errors: Error(kFormat) "<what>:<line>: <why>" for anything else: an unsupported word or
//   command, a bad number, a word twice, axis words before any G0/G1, a G1 or a move without a
//   feed, code after the program end, wrong parameter counts.
#pragma once

#include <string>
#include <vector>

namespace appfab::cam {

struct ParsedMove {
  bool rapid = false;
  double x_mm = 0, y_mm = 0, z_mm = 0;  // file frame
  double feed_mm_per_s = 0;
  double spindle_rpm = 0;
  bool spindle_on = false;
  int line = 0;
  int op = 0;  // operation: 0 until the second spindle start, then 1, ...
};

// How a file ends, for the completeness checks: a job the planner wrote ends with its spindle off
// and, in G-code, with the program end (M5, M2); a truncated file does not.
struct ProgramEnd {
  bool program_end = false;  // G-code: M2 or M30 seen (RML-1 has no program end: always false)
  int program_end_line = 0;
  bool spindle_on = false;  // the spindle is on (or armed: RML-1 !MC1 before a move) at the end
  int operations = 0;       // spindle starts (M3/M4, !MC1 followed by a move)
  int last_line = 0;        // the last line with a command
};

std::vector<ParsedMove> parse_gcode_text(const std::string& text, const std::string& what,
                                         ProgramEnd* end = nullptr);
std::vector<ParsedMove> parse_rml_text(const std::string& text, const std::string& what,
                                       ProgramEnd* end = nullptr);

double parse_toolpath_number(const std::string& text, const std::string& what, int line);

}  // namespace appfab::cam
