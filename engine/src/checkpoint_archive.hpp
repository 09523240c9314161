#pragma once
// The archives of a checkpoint's fields (checkpoint.cpp): a Writer appends each value's bytes, a
// Reader reads and checks them (and may note where each field lies), a Layout writes down each
// field's name and type. Each walks the one list of fields (checkpoint_state.hpp).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "spinshear/engine/checkpoint.hpp"

namespace spinshear::engine::checkpoint_io {

[[noreturn]] inline void corrupt(const std::string& what) {
  throw CheckpointError("checkpoint is corrupt: " + what);
}

class Writer {
 public:
  template <class T>
  void scalar(const char*, const T& value) {
    static_assert(std::is_arithmetic_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void flag(const char* name, const bool& value) {
    scalar(name, static_cast<std::uint8_t>(value ? 1 : 0));
  }
  template <class T>
  void vector(const char* name, const std::vector<T>& values) {
    static_assert(std::is_arithmetic_v<T>);
    scalar(name, static_cast<std::uint64_t>(values.size()));
    const auto* p = reinterpret_cast<const std::uint8_t*>(values.data());
    bytes.insert(bytes.end(), p, p + values.size() * sizeof(T));
  }
  template <class T, class F>
  void records(const char* name, const std::vector<T>& values, F&& each) {
    scalar(name, static_cast<std::uint64_t>(values.size()));
    for (const T& value : values) each(*this, value);
  }
  std::vector<std::uint8_t> bytes;
};

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size, std::size_t base = 0,
         std::vector<CheckpointField>* fields = nullptr)
      : data_(data), size_(size), base_(base), fields_(fields) {}
  template <class T>
  void scalar(const char* name, T& value) {
    static_assert(std::is_arithmetic_v<T>);
    if (size_ - offset_ < sizeof(T)) corrupt(std::string("it ends inside ") + name);
    std::memcpy(&value, data_ + offset_, sizeof(T));
    note(name, sizeof(T));
    offset_ += sizeof(T);
  }
  void flag(const char* name, bool& value) {
    std::uint8_t byte = 0;
    scalar(name, byte);
    if (byte > 1) corrupt(std::string(name) + " is " + std::to_string(byte) + ", not 0 or 1");
    value = byte == 1;
  }
  template <class T>
  void vector(const char* name, std::vector<T>& values) {
    const std::uint64_t count = count_of(name);
    if (count > (size_ - offset_) / sizeof(T))
      corrupt(std::string(name) + " claims " + std::to_string(count) +
              " values, more than the bytes left");
    values.resize(count);
    if (count > 0) std::memcpy(values.data(), data_ + offset_, count * sizeof(T));
    note(name, count * sizeof(T));
    offset_ += count * sizeof(T);
  }
  template <class T, class F>
  void records(const char* name, std::vector<T>& values, F&& each) {
    const std::uint64_t count = count_of(name);
    if (count > size_ - offset_)  // every record takes at least a byte
      corrupt(std::string(name) + " claims " + std::to_string(count) + " records");
    values.resize(count);
    for (T& value : values) each(*this, value);
  }
  bool at_end() const { return offset_ == size_; }

 private:
  void note(const std::string& name, std::size_t bytes) {
    if (fields_ != nullptr) fields_->push_back({name, base_ + offset_, bytes});
  }
  // The count before a vector's values or a list of records, noted as "<name>.count".
  std::uint64_t count_of(const char* name) {
    std::uint64_t count = 0;
    if (size_ - offset_ < sizeof count) corrupt(std::string("it ends inside ") + name);
    std::memcpy(&count, data_ + offset_, sizeof count);
    note(std::string(name) + ".count", sizeof count);
    offset_ += sizeof count;
    return count;
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t base_;
  std::vector<CheckpointField>* fields_;
  std::size_t offset_ = 0;
};

class Layout {
 public:
  template <class T>
  void scalar(const char* name, const T&) {
    text += std::string(name) + ":" + type<T>() + ";";
  }
  void flag(const char* name, const bool&) { text += std::string(name) + ":u8 flag;"; }
  template <class T>
  void vector(const char* name, const std::vector<T>&) {
    text += std::string(name) + ":u64 count, " + type<T>() + "[count];";
  }
  template <class T, class F>
  void records(const char* name, const std::vector<T>&, F&& each) {
    text += std::string(name) + ":u64 count, {";
    T one{};
    each(*this, one);
    text += "}[count];";
  }
  std::string text;

 private:
  template <class T>
  static std::string type() {
    const std::string kind = std::is_floating_point_v<T> ? "f" : (std::is_signed_v<T> ? "i" : "u");
    return kind + std::to_string(8 * sizeof(T));
  }
};

}  // namespace spinshear::engine::checkpoint_io
