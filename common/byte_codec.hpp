#pragma once
// Exact binary encoding of numbers, texts and arrays: what a run result sent between processes
// and a checkpoint of a run are made of. Every double keeps its bits (NaN, -0 and subnormals
// included); words are written little-endian as they lie in memory. A reader refuses a buffer
// that ends early or claims more items than it holds, naming what it was reading.
#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace dem {

static_assert(std::endian::native == std::endian::little, "the byte codec writes little-endian words as they lie in memory");

class ByteWriter {
 public:
  template <class T>
  void put(T v) {
    static_assert((std::is_trivially_copyable_v<T> && std::has_unique_object_representations_v<T>) ||
                      std::is_floating_point_v<T>, "put plain numbers or enums (no padding bytes)");
    const auto* p = reinterpret_cast<const char*>(&v);
    out_.append(p, sizeof v);
  }
  void put(bool v) { put(static_cast<std::uint8_t>(v ? 1 : 0)); }
  void put_text(std::string_view s) {
    put(static_cast<std::uint64_t>(s.size()));
    out_.append(s.data(), s.size());
  }
  // A count, then the elements as they lie in memory.
  template <class T>
  void put_array(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T> && !std::is_same_v<T, bool>);
    put(static_cast<std::uint64_t>(v.size()));
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::size_t size() const { return out_.size(); }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class ByteReader {
 public:
  // `what` names the buffer in messages ("run result", "checkpoint").
  ByteReader(std::string_view in, std::string what) : in_(in), what_(std::move(what)) {}

  template <class T>
  T get(const char* item) {
    T v;
    need(sizeof v, item);
    std::memcpy(&v, in_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  bool get_bool(const char* item) {
    const auto b = get<std::uint8_t>(item);
    if (b > 1) fail(std::string(item) + " is not a truth value");
    return b == 1;
  }
  std::string get_text(const char* item) {
    const auto n = get<std::uint64_t>(item);
    need(n, item);
    std::string s(in_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  template <class T>
  std::vector<T> get_array(const char* item) {
    const auto n = get_count(item, sizeof(T));
    std::vector<T> v(n);
    std::memcpy(v.data(), in_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  // A count of items of at least min_bytes each: refused when the rest cannot hold them.
  std::uint64_t get_count(const char* item, std::size_t min_bytes) {
    const auto n = get<std::uint64_t>(item);
    if (min_bytes > 0 && n > (in_.size() - pos_) / min_bytes)
      fail(std::string(item) + " count " + std::to_string(n) + " is more than the buffer holds");
    return n;
  }
  bool done() const { return pos_ == in_.size(); }
  std::size_t position() const { return pos_; }  // bytes read so far
  [[noreturn]] void fail(const std::string& message) const { throw std::runtime_error(what_ + ": " + message); }

 private:
  void need(std::size_t n, const char* item) const {
    if (n > in_.size() - pos_)
      fail(std::string("the buffer ends inside ") + item + " (" + std::to_string(in_.size()) + " bytes)");
  }
  std::string_view in_;
  std::string what_;
  std::size_t pos_ = 0;
};

}  // namespace dem
