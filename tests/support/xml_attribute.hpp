#pragma once
// The value of attribute `name` in an XML start tag (the VTK and ParaView files' tests).
#include <string>

#include <catch2/catch.hpp>

namespace dem::testing {

inline std::string xml_attribute(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t a = tag.find(key);
  REQUIRE(a != std::string::npos);
  const std::size_t b = a + key.size();
  return tag.substr(b, tag.find('"', b) - b);
}

}  // namespace dem::testing
