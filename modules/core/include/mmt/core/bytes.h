#pragma once
// Plain values and vectors of them packed into bytes and read back bit for bit: a work item's
// result sent between the ranks of a job (dist/), which run the same binary on machines of the
// same byte order. Not a file format: nothing here is versioned.

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace mmt {

// Numbers, and fixed-size Eigen matrices (copyable as their bytes, though Eigen declares copy
// constructors of its own).
template <typename T>
inline constexpr bool kPlain = std::is_trivially_destructible_v<T> && !std::is_pointer_v<T>;

class ByteWriter {
 public:
  template <typename T>
  void Put(const T& v) {
    static_assert(kPlain<T>);
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <typename T>
  void PutVector(const std::vector<T>& v) {
    static_assert(kPlain<T>);
    Put<uint64_t>(v.size());
    bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void PutString(std::string_view s) {
    Put<uint64_t>(s.size());
    bytes_.append(s);
  }
  // Named numbers (a report's figures, a step's timings).
  void PutNamed(const std::vector<std::pair<std::string, double>>& named) {
    Put<uint64_t>(named.size());
    for (const auto& [name, value] : named) {
      PutString(name);
      Put(value);
    }
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// Reads what ByteWriter wrote, in the same order; reading past the end throws (bytes cut short).
class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}
  template <typename T>
  T Get() {
    static_assert(kPlain<T>);
    T v;
    std::memcpy(static_cast<void*>(&v), Take(sizeof(T)), sizeof(T));  // void*: T may be an Eigen matrix (kPlain)
    return v;
  }
  template <typename T>
  std::vector<T> GetVector() {
    static_assert(kPlain<T>);
    const uint64_t n = Get<uint64_t>();
    if (n > (bytes_.size() - at_) / sizeof(T)) throw std::runtime_error("bytes: a vector longer than what is left");
    std::vector<T> v(n);
    if (n) std::memcpy(static_cast<void*>(v.data()), Take(n * sizeof(T)), n * sizeof(T));
    return v;
  }
  std::string GetString() {
    const uint64_t n = Get<uint64_t>();
    if (n > bytes_.size() - at_) throw std::runtime_error("bytes: a string longer than what is left");
    return std::string(Take(n), n);
  }
  // A count written with Put<uint64_t>, of things of at least `bytes_each` each still to read.
  size_t GetCount(size_t bytes_each) {
    const uint64_t n = Get<uint64_t>();
    if (bytes_each && n > (bytes_.size() - at_) / bytes_each) throw std::runtime_error("bytes: a count larger than what is left");
    return n;
  }
  std::vector<std::pair<std::string, double>> GetNamed() {
    std::vector<std::pair<std::string, double>> named(GetCount(sizeof(uint64_t) + sizeof(double)));
    for (auto& [name, value] : named) {
      name = GetString();
      value = Get<double>();
    }
    return named;
  }
  bool AtEnd() const { return at_ == bytes_.size(); }

 private:
  const char* Take(size_t n) {
    if (n > bytes_.size() - at_) throw std::runtime_error("bytes: cut short");
    const char* p = bytes_.data() + at_;
    at_ += n;
    return p;
  }
  std::string_view bytes_;
  size_t at_ = 0;
};

}  // namespace mmt
