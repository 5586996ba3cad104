// Errors in what the user gives lpcal: the file, the place in it, and what is wrong.
// Thrown by the readers, caught at the tool boundary, printed, exit code 2.
#ifndef LPCAL_IO_INPUT_ERROR_H_
#define LPCAL_IO_INPUT_ERROR_H_

#include <stdexcept>
#include <string>

namespace lpcal {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& place, const std::string& what)
      : std::runtime_error(Compose(file, place, what)), file_(file), place_(place), what_(what) {}
  const std::string& file() const { return file_; }
  const std::string& place() const { return place_; }
  const std::string& detail() const { return what_; }

 private:
  static std::string Compose(const std::string& file, const std::string& place,
                             const std::string& what) {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (!place.empty()) s += ": " + place;
    return s + ": " + what;
  }
  std::string file_, place_, what_;
};

// nlohmann::json's exception text without its "[json.exception.parse_error.101] " tag:
// "parse error at line 1, column 5: ..." or "number overflow parsing '1e999'".
template <typename JsonException>
std::string JsonErrorText(const JsonException& e) {
  std::string what = e.what();
  const size_t tag_end = what.rfind("] ", 40);
  if (what.rfind("[json.exception.", 0) == 0 && tag_end != std::string::npos)
    what = what.substr(tag_end + 2);
  if (e.id == 406) what += " (numbers must fit a double)";
  return what;
}

}  // namespace lpcal

#endif  // LPCAL_IO_INPUT_ERROR_H_
