// Small helpers shared by the camera, capture and calibration file readers and writers.
//
// Contract
//   fnv1a_hex(bytes): the 64-bit FNV-1a hash (Fowler–Noll–Vo; offset basis 14695981039346656037,
//     prime 1099511628211) as 16 lowercase hex digits: content ids of geometries, plans,
//     calibrations and the integrity check of session frames (not cryptographic).
//   utc_now_iso8601(): "YYYY-MM-DDTHH:MM:SSZ".
//   The JSON field helpers the readers share live in appfab/io/json_fields.h.
#pragma once

#include <string>
#include <string_view>

namespace appfab::camera {

std::string fnv1a_hex(std::string_view bytes);
std::string utc_now_iso8601();

}  // namespace appfab::camera
