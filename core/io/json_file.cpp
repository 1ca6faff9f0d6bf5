#include "cutpoint/io/json_file.h"

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"

namespace cutpoint {

nlohmann::json readJsonFile(const std::string& file) {
  const std::string text = readFileText(file);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, std::string("not valid JSON: ") + e.what());
  }
}

nlohmann::json readJsonObject(const std::string& file, const std::string& what) {
  nlohmann::json j = readJsonFile(file);
  if (!j.is_object()) throw InputError(file, what + " must be a JSON object");
  return j;
}

}  // namespace cutpoint
