// Text inside XML (the SVG plots, the Mitsuba 3 scene export).
//
// Contract
//   xml_escape(s): s with & < > " ' written as the five predefined entities, so it may stand in
//   element content and in a quoted attribute value. No errors.
#pragma once

#include <string>
#include <string_view>

namespace appfab {

std::string xml_escape(std::string_view s);

}  // namespace appfab
