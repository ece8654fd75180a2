// Byte writer and bounds-checked reader for server/worker_protocol.cpp. Numbers are in host
// byte order (both ends are the same executable). The reader never reads past its input and
// never allocates more than the bytes left could hold: the first failure sticks, later reads
// return zeros, and failure() says what went wrong.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace swatchd::server::wire {

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void u16(std::uint16_t v) { pod(v); }
  void u32(std::uint32_t v) { pod(v); }
  void u64(std::uint64_t v) { pod(v); }
  void i32(std::int32_t v) { pod(v); }
  void f32(float v) { pod(v); }
  void f64(double v) { pod(v); }
  void boolean(bool v) { pod(std::uint8_t(v ? 1 : 0)); }
  void str(std::string_view s) {
    u64(s.size());
    out_.append(s);
  }
  template <class T>
  void pod_vector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    u64(v.size());
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void reserve(std::size_t bytes) { out_.reserve(bytes); }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}

  template <class T>
  void pod(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (!need(sizeof(T), "cut short")) {
      v = T{};
      return;
    }
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
  }
  void u16(std::uint16_t& v) { pod(v); }
  void u32(std::uint32_t& v) { pod(v); }
  void u64(std::uint64_t& v) { pod(v); }
  void i32(std::int32_t& v) { pod(v); }
  void f32(float& v) { pod(v); }
  void f64(double& v) { pod(v); }
  void boolean(bool& v) {
    std::uint8_t b = 0;
    pod(b);
    if (b > 1) fail("a boolean that is neither 0 nor 1");
    v = b == 1;
  }
  // An enum stored as u32, at most `max` (its last enumerator).
  template <class E>
  E enumeration(std::uint32_t max) {
    std::uint32_t v = 0;
    pod(v);
    if (v > max) {
      fail("an enum value out of range");
      v = 0;
    }
    return E(v);
  }
  // A count of elements that take at least `min_bytes` each: never more than the bytes left.
  std::size_t count(std::size_t min_bytes) {
    std::uint64_t n = 0;
    pod(n);
    if (failed_) return 0;
    if (min_bytes == 0) min_bytes = 1;
    if (n > (in_.size() - pos_) / min_bytes) {
      fail("a count larger than the bytes that follow");
      return 0;
    }
    return std::size_t(n);
  }
  void str(std::string& s) {
    const std::size_t n = count(1);
    s.assign(in_.substr(failed_ ? 0 : pos_, n));
    pos_ += n;
  }
  template <class T>
  void pod_vector(std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t n = count(sizeof(T));
    v.resize(n);
    if (n) std::memcpy(v.data(), in_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }

  bool failed() const { return failed_; }
  const std::string& failure() const { return failure_; }
  bool at_end() const { return pos_ == in_.size(); }

 private:
  bool need(std::size_t n, const char* why) {
    if (failed_) return false;
    if (in_.size() - pos_ < n) {
      fail(why);
      return false;
    }
    return true;
  }
  void fail(const char* why) {
    if (!failed_) failure_ = why;
    failed_ = true;
  }

  std::string_view in_;
  std::size_t pos_ = 0;
  bool failed_ = false;
  std::string failure_;
};

}  // namespace swatchd::server::wire
