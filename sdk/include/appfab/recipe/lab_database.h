// The lab's measurement database (spec §3.5.1, §3.9.2): design its dilution sets for a pigment set,
// build it from measured samples and the concentrations they were mixed with, and grow it with
// fabricated replicas ("the local method training database also includes the replicas", §3.9.2).
//
// Contract
//   Design (§3.5.1). For a pigment set Σ (nominal values, e.g. data/pigments/table_3_1.json, or the
//   estimate from pilots below) and a sample thickness d (mm, finite), every non-base, non-white
//   pigment p gets a dilution set of options.levels samples, each mixed with white at
//   options.white_fraction (0.05 %), and white gets its own set (white alone). Predictions use the
//   forward model (fit/forward.h: ρ table, eq. 3.2, and the QD profile under the §3.4 fibre's disk,
//   eq. 3.1), radii from options.first_visible_mm (0.9 mm, §3.4) on:
//     lowest level of a colour  the smallest c_p whose predicted appearance differs from white
//                               alone (same white, same d) by Σ_λ F >= options.min_distance
//                               (eq. 3.7 with E of eq. 3.9 over the first min_profile_mm of profile);
//     highest level             the largest c_p (<= options.max_fraction and <= what the weighing
//                               plan can mix: a quarter of the master batch in the pre-catalyst mix
//                               of a two-pigment sample, dilution.h) whose profile stays measurable — above
//                               10^−profile_decades of its value at the first visible radius — for >=
//                               min_profile_mm (3 mm);
//     optical thickness         σt d >= options.min_optical_thickness (10) in every band of every
//                               sample;
//     levels                    geometric between lowest and highest (both included).
//   White: from the smallest fraction (>= white_fraction) that meets the optical thickness, up to
//   white_span times it (capped by the profile rule and max_fraction). A set whose lowest level is
//   above its highest, or whose samples cannot reach the optical thickness at d, is Error
//   (kInvalidArgument) naming the pigment, the two levels or the band and the thickness needed —
//   the request cannot be met; nothing is written. The design includes the weighing plan of every
//   sample (recipe/dilution.h, plan_dilutions with options.dilution). options.use restricts the colour
//   sets to the pigments it names (white's set is always made; an unknown name is Error(kNotFound)).
//   Pilots: estimate_from_pilots(pilots, model, nominal) — one or two measured samples per pigment
//   (a Database: white alone, and each colour with white, as build_database makes it): the
//   single-material fit (§3.5.2) of each sample, then per band white's Σ = mean of (M − c_base Σ_base)
//   / c_white over the white-only pilots and each colour's Σ the least-squares solution of
//   c_p Σ_p = M − c_white Σ_white − c_base Σ_base over its pilots (clamped to >= 0); the base is the
//   nominal set's when given, else 0. Error(kInvalidArgument) naming a pigment without a pilot.
//   Build: build_database(design samples, measurements) pairs every measurement with the design
//   row of its `sample` name (Error(kInvalidArgument) naming an unmatched measurement, a duplicate or
//   a pigment the components do not list); components are the design's pigments plus "base".
//   Add: add_sample(db, measurement, recipe, what) appends a sample with the recipe's concentrations
//   (base = the rest), dilution set "replica", and the recipe and its provenance recorded in the
//   measurement's provenance ("database_add"); Error(kInvalidArgument) for a pigment the database does
//   not list, bands or eta that differ from the database's, or a sample name already present. The
//   database passed in is not modified (the caller writes the result atomically).
//   JSON: "appfab.database_design" v1 (docs/formats.md).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "appfab/fit/forward.h"
#include "appfab/fit/pigments.h"
#include "appfab/io/measurement.h"
#include "appfab/recipe/dilution.h"
#include "appfab/recipe/recipe.h"

namespace appfab::recipe {

struct DesignOptions {
  double thickness_mm = 30.0;           // §3.5.1: samples 2–4 cm thick
  int levels = 3;                       // per colour dilution set
  int white_levels = 4;                 // white-only set
  double white_fraction = 0.0005;       // §3.5.1: colours mixed with 0.05 % white
  double white_span = 8.0;              // white set: highest / lowest
  double min_distance = 2e-3;           // Σ_λ F from white alone (about the spec's replica distances)
  double min_profile_mm = 3.0;          // §3.5.1: "the smallest measurable profile is at least 3 mm long"
  double profile_decades = 3.0;         // measurable: within 10^-3 of the first visible value
  double min_optical_thickness = 10.0;  // §3.5.1
  double max_fraction = kMasterBatchFraction;
  double first_visible_mm = 0.9;   // §3.4
  double fibre_diameter_mm = 1.0;  // §3.4: the profile's light enters through a 1 mm fibre
  DilutionOptions dilution;        // the weighing plan
  std::vector<std::string> use;    // the pigments to design sets for (empty: all; white always)
  void validate() const;
};

struct DesignSample {
  std::string name, dilution_set;
  std::map<std::string, double> concentrations;  // pigments only; base = rest
  double min_optical_thickness = 0;              // min over bands of σt d
  double profile_length_mm = 0;                  // min over bands
  double distance_from_white = 0;                // Σ_λ F from white alone (colour sets)
};

struct DesignSet {
  std::string pigment;
  double lowest = 0, highest = 0;  // fractions
  std::string lowest_reason, highest_reason;
};

struct DatabaseDesign {
  std::string pigments_source;
  DesignOptions options;
  std::vector<DesignSet> sets;
  std::vector<DesignSample> samples;
  DilutionPlan plan;
  std::vector<Recipe> recipes() const;  // one per sample (name, concentrations, thickness)
};

DatabaseDesign design_database(const fit::PigmentSet& pigments, const fit::ForwardModel& model,
                               const DesignOptions& options, const std::string& pigments_source);

fit::PigmentSet estimate_from_pilots(const Database& pilots, const fit::ForwardModel& model,
                                     const fit::PigmentSet* nominal);

inline constexpr int kDatabaseDesignFormatVersion = 1;
nlohmann::json to_json(const DatabaseDesign& d);
// The sample rows of a design file (name, dilution_set, concentrations); errors name the file.
std::vector<DesignSample> read_design_samples(const std::string& path);

Database build_database(const std::vector<DesignSample>& design, const std::vector<Measurement>& measurements,
                        const std::vector<std::string>& measurement_what);

Database add_sample(const Database& db, const Measurement& m, const Recipe& r,
                    const std::string& measurement_what, const std::string& recipe_what);

}  // namespace appfab::recipe
