// SPDX-License-Identifier: MIT
#include "section_configs.hpp"

namespace att {

void SectionConfigs::set(std::string_view name, std::any settings) {
  for (Item& i : items_)
    if (i.name == name) {
      i.settings = std::move(settings);
      return;
    }
  items_.push_back(Item{std::string(name), std::move(settings)});
}

}  // namespace att
