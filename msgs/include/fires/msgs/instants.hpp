// fires/msgs/instants.hpp — rewriting the CLOCK_MONOTONIC instants a message carries in its payload.
//
// The schemas' naming rule (msgs/schemas/*.fbs): a `long` or `[long]` field whose name ends in `_ns`
// is an instant on CLOCK_MONOTONIC (0 = not set), never a duration. A replay that moves a recording
// onto the replay's clock must move these together with the envelope's source_ns — otherwise a node
// that compares a payload instant (a BlobList's exposure_start_ns) with an envelope time (an IMU
// sample's source_ns) sees the recording's age as a time difference.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string_view>

namespace fires::msgs {

/// Replaces, in place, every non-zero instant of a buffer of type `type_name` — each `_ns` field of
/// base type long, and each element of a `_ns` vector of long, in the root table and in every table
/// it references (fields, vectors of tables) — by `map(instant)`. Fields absent from the buffer
/// (default 0) stay absent. Returns how many values were rewritten.
/// Precondition: verify_by_name(type_name, data, size) holds. Throws std::invalid_argument for an
/// unknown type.
std::size_t remap_instants(std::string_view type_name, std::uint8_t* data, std::size_t size,
                           const std::function<std::int64_t(std::int64_t)>& map);

}  // namespace fires::msgs
