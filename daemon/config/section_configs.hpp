// SPDX-License-Identifier: MIT
#pragma once
// Config sections owned by their parts: a registry entry (a sensor driver's, an
// output's) parses its own section into its own struct, and the config keeps the
// result here by name, knowing none of the structs.
#include <any>
#include <string>
#include <string_view>
#include <vector>

namespace att {

// Parsed config sections of the parts that own one, by name (each sensor driver's
// [sensor.<name>], each output's [<name>]), each in the part's own settings struct. A
// part absent here runs with the defaults of its struct.
class SectionConfigs {
 public:
  void set(std::string_view name, std::any settings);
  // The settings of `name` as T, or T's defaults when none were parsed.
  template <class T>
  const T& get(std::string_view name) const {
    for (const Item& i : items_)
      if (i.name == name)
        if (const T* t = std::any_cast<T>(&i.settings)) return *t;
    return defaults<T>();
  }
  // For tests and tools that adjust one part's settings.
  template <class T>
  T& edit(std::string_view name) {
    for (Item& i : items_)
      if (i.name == name)
        if (T* t = std::any_cast<T>(&i.settings)) return *t;
    set(name, T{});
    return *std::any_cast<T>(&items_.back().settings);
  }

 private:
  // T's defaults, made once. GCC 12 with the package's hardening flags (-O2, fortify)
  // reports the guarded static's std::string members as maybe uninitialized when this
  // is inlined into a constant table's lambdas (a false positive: the guard orders it).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
  template <class T>
  static const T& defaults() {
    static const T kDefaults{};
    return kDefaults;
  }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

  struct Item {
    std::string name;
    std::any settings;
  };
  std::vector<Item> items_;
};

}  // namespace att
