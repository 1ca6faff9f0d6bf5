// Reading a JSON file for the loaders: one place turns a missing file or
// invalid JSON into an InputError naming the file. Internal to the core's
// .cpp files (nlohmann-json is a private dependency).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace cutpoint {

nlohmann::json readJsonFile(const std::string& file);
// As readJsonFile, and the document must be an object: otherwise
// "<what> must be a JSON object".
nlohmann::json readJsonObject(const std::string& file, const std::string& what);

}  // namespace cutpoint
