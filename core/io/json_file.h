// JSON files for the core: one place turns a missing file or invalid JSON
// into an InputError naming the file, and one place decides how numbers are
// written. Internal to the core's .cpp files and the app (nlohmann-json is a
// private dependency of the core).
#pragma once
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace cutpoint {

nlohmann::json readJsonFile(const std::string& file);
// As readJsonFile, and the document must be an object: otherwise
// "<what> must be a JSON object".
nlohmann::json readJsonObject(const std::string& file, const std::string& what);

// Numbers for every writer. A float is stored as the double nearest its
// shortest decimal form, so it is written `0.829` rather than the 17 digits of
// the double it widens to (`0.8289999961853027`) and reads back as the same
// float. Doubles keep their own shortest round-trip form. Non-finite values
// become null (JSON has no inf or NaN).
nlohmann::json jsonNumber(float v);
nlohmann::json jsonNumber(double v);
nlohmann::json jsonArray(const Eigen::Vector3f& v);
nlohmann::json jsonArray(const Eigen::Vector3d& v);
// The text every writer puts in a file: `j` laid out as nlohmann's dump()
// with `indent` (-1 = one line), every float number in its shortest
// round-trip form, invalid UTF-8 in strings (a Latin-1 file name) replaced
// rather than thrown on, and a final newline.
std::string dumpJson(const nlohmann::json& j, int indent = 2);

}  // namespace cutpoint
