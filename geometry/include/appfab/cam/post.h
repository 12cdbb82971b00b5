// Post-processors: a Plan as RML-1 (Roland EGX-600) or ISO G-code text, and its JSON summary.
//
// Contract
//   write_gcode: G21 (mm), G90 (absolute), G17, then per operation S<rpm> M3, G0 to safe Z, G0/G1
//   moves with F in mm/min, M5 and M2 at the end. Coordinates in the Setup's output frame with
//   3 decimals. A header of comments names the job, machine, tool(s), stock, origin and the
//   estimated time, and carries a machine-readable setup line "(appfab-setup k=v ...)".
//   write_rml: RML-1 (Roland RML-1 Programming Guideline): ";;^IN;" initialise, "^PA;" absolute,
//   "!RC<rpm>;" spindle speed, "!MC1;"/"!MC0;" spindle on/off, "V<mm/s>;" the speed of the 3-D
//   "Z x,y,z;" moves, coordinates as integers in 0.01 mm steps, relative to the user origin.
//   RML-1 has no comment syntax (unknown characters raise error 1 on the machine), so the header
//   (job, tool, stock, estimated time, setup) goes into the JSON summary written beside the file
//   (<out>.json); write_plan() writes both, the toolpath first (a failed run leaves no summary
//   without its toolpath).
//   summary_json: {"format": "appfab.cam_summary", "version": 1, job, machine, tool(s),
//   toolpoints, estimated_minutes, bounds_mm {x,y,z {min,max}}, max_gouge_mm, scallop_mm, setup}.
//   setup_from_json(f): the set-up setup_json writes, read back through f (appfab/io/json_fields.h):
//   the summary's "setup" or the G-code header's "(appfab-setup ...)" fields. Every field is
//   required and every number finite; origin is model, stock-corner or stock-centre.
//   read_summary(path): the summary write_plan writes beside a toolpath (<toolpath>.json): its
//   header (format "appfab.cam_summary", newest version 1), its set-up and the number of
//   operations its "tools" lists. Read through read_json_file (the input limits of json_file.h).
//   Errors: Error(kInvalidArgument) when a coordinate does not fit RML-1's long range, or a feed
//   or spindle value is outside the machine's range; Error(kIo) from the atomic writes. The
//   readers throw Error(kFormat) "'<file>': <field.path>: <why>" ("'job.rml.json': setup.stock_mm[2]:
//   must be a finite number, got null (NaN or infinity)"), Error(kIo) for a file they cannot read.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "appfab/cam/toolpath.h"
#include "appfab/io/json_fields.h"

namespace appfab::cam {

std::string write_gcode(const Plan& plan);
std::string write_rml(const Plan& plan);
nlohmann::json summary_json(const Plan& plan);
nlohmann::json setup_json(const Setup& setup);
Setup setup_from_json(const JsonField& f);

inline constexpr int kCamSummaryVersion = 1;  // "appfab.cam_summary" (docs/formats.md)

// What a reader takes from a toolpath's summary file.
struct SummaryFile {
  Setup setup;
  int operations = 0;  // entries of "tools": one per operation (spindle start) of the toolpath
};
SummaryFile read_summary(const std::string& path);

// Writes the toolpath (format from machine.language unless `language` overrides) and <out>.json.
void write_plan(const Plan& plan, const std::string& out_path, Language language);

}  // namespace appfab::cam
