// SPDX-License-Identifier: Apache-2.0
#include "reach/plugin/registry.h"

#include <set>
#include <utility>

#include "reach/core/error.h"

namespace reach {

std::string_view to_string(TypeKind kind) {
  for (const auto& [name, k] : kTypeKindNames)
    if (k == kind) return name;
  return "unknown";
}

std::optional<TypeKind> type_kind_from_string(std::string_view name) {
  for (const auto& [n, k] : kTypeKindNames)
    if (n == name) return k;
  return std::nullopt;
}

const Parameter* TypeEntry::parameter(std::string_view key) const {
  for (const auto& p : parameters)
    if (p.name == key) return &p;
  return nullptr;
}

namespace {

// The factory alternative each kind must hold.
std::size_t factory_index(TypeKind kind) {
  switch (kind) {
    case TypeKind::Model:
      return 0;
    case TypeKind::Dynamics:
      return 1;
    case TypeKind::NoiseDistribution:
      return 2;
    case TypeKind::Set:
      return 3;
    case TypeKind::Solver:
      return 4;
    case TypeKind::Section:
      return 5;
  }
  return 0;
}

bool factory_is_set(const Factory& f) {
  return std::visit([](const auto& fn) { return static_cast<bool>(fn); }, f);
}

}  // namespace

void Registry::add_plugin(PluginInfo info) {
  REACH_THROW_UNLESS(!info.name.empty(), PluginError, "registry: a plugin needs a name");
  const std::string name = info.name;
  REACH_THROW_UNLESS(plugins_.emplace(name, std::move(info)).second, PluginError,
                     "registry: plugin '" << name << "' is registered twice");
  current_provider_ = name;
}

void Registry::add(TypeEntry entry) {
  const std::string what = std::string(to_string(entry.kind)) + " type '" + entry.name + "'";
  REACH_THROW_UNLESS(!entry.name.empty(), PluginError, "registry: a type needs a name");
  REACH_THROW_UNLESS(
      entry.factory.index() == factory_index(entry.kind) && factory_is_set(entry.factory),
      PluginError, "registry: " << what << " has no factory of its kind");
  std::set<std::string> keys;
  for (const auto& p : entry.parameters)
    REACH_THROW_UNLESS(keys.insert(p.name).second && p.name != "type", PluginError,
                       "registry: " << what << " declares parameter '" << p.name << "' twice"
                                    << (p.name == "type" ? " (\"type\" is implied)" : ""));
  entry.provider = current_provider_;
  auto key = std::make_pair(entry.kind, entry.name);
  if (auto it = entries_.find(key); it != entries_.end())
    REACH_THROW(PluginError, "registry: " << what << " is registered twice (by "
                                          << it->second.provider << " and by " << entry.provider
                                          << ")");
  entries_.emplace(std::move(key), std::move(entry));
}

void Registry::merge(Registry&& other) {
  for (const auto& [key, entry] : other.entries_)
    if (auto it = entries_.find(key); it != entries_.end())
      REACH_THROW(PluginError, "registry: " << to_string(key.first) << " type '" << key.second
                                            << "' is registered twice (by " << it->second.provider
                                            << " and by " << entry.provider << ")");
  for (const auto& [name, info] : other.plugins_)
    REACH_THROW_UNLESS(!plugins_.count(name), PluginError,
                       "registry: plugin '" << name << "' is registered twice");
  for (auto& [key, entry] : other.entries_)
    entries_.emplace(key, std::move(entry));
  for (auto& [name, info] : other.plugins_)
    plugins_.emplace(name, std::move(info));
  other.entries_.clear();
  other.plugins_.clear();
}

const TypeEntry* Registry::find(TypeKind kind, std::string_view name) const {
  auto it = entries_.find(std::make_pair(kind, std::string(name)));
  return it == entries_.end() ? nullptr : &it->second;
}

std::vector<const TypeEntry*> Registry::entries(TypeKind kind) const {
  std::vector<const TypeEntry*> out;
  for (const auto& [key, entry] : entries_)
    if (key.first == kind) out.push_back(&entry);
  return out;
}

std::vector<const TypeEntry*> Registry::all() const {
  std::vector<const TypeEntry*> out;
  for (const auto& [key, entry] : entries_)
    out.push_back(&entry);
  return out;
}

std::string Registry::names(TypeKind kind) const {
  std::string out;
  for (const auto* e : entries(kind))
    out += (out.empty() ? "\"" : ", \"") + e->name + "\"";
  return out;
}

const PluginInfo* Registry::plugin(std::string_view name) const {
  auto it = plugins_.find(name);
  return it == plugins_.end() ? nullptr : &it->second;
}

std::vector<const PluginInfo*> Registry::plugins() const {
  std::vector<const PluginInfo*> out;
  for (const auto& [name, info] : plugins_)
    out.push_back(&info);
  return out;
}

}  // namespace reach
