// Rewriting the payload instants of a message by reflection (fires/msgs/instants.hpp).
#include "fires/msgs/instants.hpp"

#include <stdexcept>
#include <string>

#include <flatbuffers/reflection.h>

#include "fires/msgs/schema.hpp"

namespace fires::msgs {

namespace {

bool is_instant(const reflection::Field& f) { return f.name()->string_view().ends_with("_ns"); }

std::size_t remap_table(const reflection::Schema& s, const reflection::Object& obj, flatbuffers::Table& table,
                        const std::function<std::int64_t(std::int64_t)>& map, int depth) {
  if (depth > 32) return 0;  // the schemas nest a few levels; a deeper chain is not ours to walk
  std::size_t n = 0;
  for (const auto* f : *obj.fields()) {
    if (!table.CheckField(f->offset())) continue;  // absent: the default (0, not set)
    const auto bt = f->type()->base_type();
    if (bt == reflection::Long && is_instant(*f)) {
      const auto v = flatbuffers::GetFieldI<std::int64_t>(table, *f);
      if (v != 0 && flatbuffers::SetField<std::int64_t>(&table, *f, map(v))) ++n;
    } else if (bt == reflection::Obj) {
      const auto* sub = s.objects()->Get(f->type()->index());
      if (sub->is_struct()) continue;  // no struct carries an instant
      if (auto* t = flatbuffers::GetFieldT(table, *f)) n += remap_table(s, *sub, *t, map, depth + 1);
    } else if (bt == reflection::Vector) {
      const auto et = f->type()->element();
      if (et == reflection::Long && is_instant(*f)) {
        if (auto* v = flatbuffers::GetFieldV<std::int64_t>(table, *f))
          for (flatbuffers::uoffset_t i = 0; i < v->size(); ++i)
            if (const auto x = v->Get(i); x != 0) {
              v->Mutate(i, map(x));
              ++n;
            }
      } else if (et == reflection::Obj) {
        const auto* sub = s.objects()->Get(f->type()->index());
        if (sub->is_struct()) continue;
        if (auto* v = flatbuffers::GetFieldV<flatbuffers::Offset<flatbuffers::Table>>(table, *f))
          for (flatbuffers::uoffset_t i = 0; i < v->size(); ++i)
            n += remap_table(s, *sub, *const_cast<flatbuffers::Table*>(v->Get(i)), map, depth + 1);
      }
    }
  }
  return n;
}

}  // namespace

std::size_t remap_instants(std::string_view type_name, std::uint8_t* data, std::size_t size,
                           const std::function<std::int64_t(std::int64_t)>& map) {
  const auto* obj = find_type(type_name);
  if (!obj) throw std::invalid_argument("remap_instants: unknown message type " + std::string(type_name));
  if (size == 0) return 0;
  return remap_table(reflection_schema(), *obj, *flatbuffers::GetAnyRoot(data), map, 0);
}

}  // namespace fires::msgs
