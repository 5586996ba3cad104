// Errors in what the user gives lpcal: the file, the place in it, and what is wrong.
// Thrown by the readers, caught at the tool boundary, printed, exit code 2.
#ifndef LPCAL_IO_INPUT_ERROR_H_
#define LPCAL_IO_INPUT_ERROR_H_

#include <sys/stat.h>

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

// No lpcal file nests JSON deeper than a few levels; deeper input is refused before it can
// cost memory or stack.
constexpr size_t kMaxJsonDepth = 64;

// Refuses a path that names a folder (which opens, but reads as an empty or failing stream).
// Throws InputError.
void RefuseFolder(const std::string& path);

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

inline void RefuseFolder(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    throw InputError(path, "", "is a folder, not a file");
  }
}

}  // namespace lpcal

#endif  // LPCAL_IO_INPUT_ERROR_H_
