// fires/msgs/schema.hpp — runtime access to the embedded message schemas: structural type
// hashes, verification of a buffer of any type named at run time, JSON printing, schema text.
//
// Everything here reads the binary reflection schema (BFBS) compiled into fires_msgs from
// msgs/schemas/all.fbs, so a tool such as `fires tap` can handle every message family without
// knowing the C++ types.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fires/msgs/messages.hpp"

namespace reflection {
struct Schema;
struct Object;
}  // namespace reflection

namespace fires::msgs {

/// The embedded reflection schema of all message families.
const reflection::Schema& reflection_schema();

/// Table object of a fully qualified or short ("PenPose") type name, or nullptr when unknown.
const reflection::Object* find_type(std::string_view name);

/// Fully qualified name for a short or qualified name, or nullopt when no such table exists.
std::optional<std::string> qualify_type_name(std::string_view name);

/// Every table type usable as a message payload (fully qualified names, sorted).
const std::vector<std::string>& message_type_names();

/// Structural hash of a type: FNV-1a over field names, ids, types and every referenced type,
/// recursively. Independent of comments and field order in the file; changes whenever the
/// binary layout or meaning of a field changes. Returns 0 for an unknown type.
std::uint64_t schema_hash(std::string_view type_name);

template <Message T>
std::uint64_t schema_hash() {
  static const std::uint64_t h = schema_hash(type_name<T>());
  return h;
}

/// Verifies a buffer as type `type_name` by reflection (same guarantees as verify<T>()).
bool verify_by_name(std::string_view type_name, const std::uint8_t* data, std::size_t size);

/// Options for to_json().
struct JsonOptions {
  /// Vectors longer than this are summarised (length, min/max/mean for numbers); 0 = never.
  std::size_t max_array = 32;
  /// Keep only these dotted field paths (e.g. "tip.x", "leds"); empty = all fields.
  std::vector<std::string> fields;
};

/// JSON text of a verified buffer of the given type. Enums print by name, NaN/inf as null.
/// Precondition: verify_by_name(type_name, data, size) holds. Throws std::invalid_argument
/// for an unknown type.
std::string to_json(std::string_view type_name, const std::uint8_t* data, std::size_t size,
                    const JsonOptions& options = {});

/// Schema text (.fbs) of the family declaring the type, preceded by the families it includes,
/// so a recording can store a self-contained description. Empty for an unknown type.
std::string schema_text(std::string_view type_name);

}  // namespace fires::msgs
