// Embedded reflection schema: lookup, structural hashing, verification by name, schema text.
#include "fires/msgs/schema.hpp"

#include <algorithm>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include <flatbuffers/reflection.h>

namespace fires::msgs {
namespace detail {
extern const unsigned char kBfbs[];
extern const std::size_t kBfbsSize;
struct FamilyText {
  std::string_view name;
  std::string_view text;
};
extern const FamilyText kFamilies[];
extern const std::size_t kFamilyCount;
}  // namespace detail

namespace {
constexpr std::string_view kNamespace = "fires.msgs.";
const reflection::Schema* reflection_schema_ptr() { return &reflection_schema(); }

const reflection::Schema& load_schema() {
  flatbuffers::Verifier v(detail::kBfbs, detail::kBfbsSize);
  if (!reflection::VerifySchemaBuffer(v))
    throw std::logic_error("fires_msgs: the embedded reflection schema is corrupt");
  return *reflection::GetSchema(detail::kBfbs);
}

class Fnv1a {
 public:
  void add(std::string_view s) {
    for (unsigned char c : s) byte(c);
    byte(0xff);  // separator so "ab","c" != "a","bc"
  }
  void add(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) byte(static_cast<unsigned char>(v >> (8 * i)));
  }
  std::uint64_t value() const { return h_; }

 private:
  void byte(unsigned char c) {
    h_ ^= c;
    h_ *= 0x100000001b3ull;
  }
  std::uint64_t h_ = 0xcbf29ce484222325ull;
};

class Hasher {
 public:
  explicit Hasher(const reflection::Schema& s) : s_(s) {}

  std::uint64_t object(int index) {
    if (auto it = done_.find(index); it != done_.end()) return it->second;
    const auto* obj = s_.objects()->Get(index);
    Fnv1a h;
    h.add(std::string_view("table"));
    h.add(obj->name()->string_view());
    if (in_progress_.count(index)) return h.value();  // recursive type: name stands for it
    in_progress_.insert(index);
    h.add(static_cast<std::uint64_t>(obj->is_struct()));
    h.add(static_cast<std::uint64_t>(obj->bytesize()));
    h.add(static_cast<std::uint64_t>(obj->minalign()));
    std::vector<const reflection::Field*> fields(obj->fields()->begin(), obj->fields()->end());
    std::sort(fields.begin(), fields.end(), [](auto* a, auto* b) { return a->id() < b->id(); });
    for (const auto* f : fields) {
      h.add(f->name()->string_view());
      h.add(static_cast<std::uint64_t>(f->id()));
      h.add(static_cast<std::uint64_t>(f->offset()));
      h.add(static_cast<std::uint64_t>(f->deprecated()));
      h.add(static_cast<std::uint64_t>(f->default_integer()));
      h.add(std::bit_cast<std::uint64_t>(f->default_real()));
      type(h, *f->type());
    }
    in_progress_.erase(index);
    done_[index] = h.value();
    return h.value();
  }

 private:
  void type(Fnv1a& h, const reflection::Type& t) {
    h.add(static_cast<std::uint64_t>(t.base_type()));
    h.add(static_cast<std::uint64_t>(t.element()));
    h.add(static_cast<std::uint64_t>(t.fixed_length()));
    if (t.index() < 0) return;
    const auto bt =
        t.base_type() == reflection::Vector || t.base_type() == reflection::Array ? t.element() : t.base_type();
    if (bt == reflection::Obj) {
      h.add(object(t.index()));
    } else {  // enum or union
      const auto* e = s_.enums()->Get(t.index());
      h.add(e->name()->string_view());
      for (const auto* v : *e->values()) {
        h.add(v->name()->string_view());
        h.add(static_cast<std::uint64_t>(v->value()));
      }
    }
  }

  const reflection::Schema& s_;
  std::unordered_map<int, std::uint64_t> done_;
  std::set<int> in_progress_;
};

std::string_view family_of(const reflection::Object& obj) {
  // declaration_file looks like "//camera.fbs" (relative to the schema root).
  if (!obj.declaration_file()) return {};
  std::string_view f = obj.declaration_file()->string_view();
  if (auto slash = f.find_last_of('/'); slash != std::string_view::npos) f.remove_prefix(slash + 1);
  if (f.ends_with(".fbs")) f.remove_suffix(4);
  return f;
}

std::string_view family_text(std::string_view family) {
  for (std::size_t i = 0; i < detail::kFamilyCount; ++i)
    if (detail::kFamilies[i].name == family) return detail::kFamilies[i].text;
  return {};
}

void collect_family(std::string_view family, std::vector<std::string_view>& order) {
  if (std::find(order.begin(), order.end(), family) != order.end()) return;
  const std::string text(family_text(family));
  static const std::regex include_re(R"re(include\s+"([A-Za-z0-9_]+)\.fbs"\s*;)re");
  for (std::sregex_iterator it(text.begin(), text.end(), include_re), end; it != end; ++it) {
    const std::string inc = (*it)[1];
    for (std::size_t i = 0; i < detail::kFamilyCount; ++i)
      if (detail::kFamilies[i].name == inc) collect_family(detail::kFamilies[i].name, order);
  }
  order.push_back(family);
}
/// Which objects (recursively) hold vectors whose elements need 8-byte alignment; computed
/// once, then read-only (safe from any thread).
class AlignmentPlan {
 public:
  explicit AlignmentPlan(const reflection::Schema& s) : s_(s), needs_(s.objects()->size(), -1) {
    for (int i = 0; i < static_cast<int>(needs_.size()); ++i) compute(i);
  }

  bool needs(int index) const { return needs_[index] == 1; }

  bool check(int index, const flatbuffers::Table& table) const {
    for (const auto* f : *s_.objects()->Get(index)->fields()) {
      const auto* t = f->type();
      if (!table.CheckField(f->offset())) continue;
      if (t->base_type() == reflection::Vector) {
        const auto* v = flatbuffers::GetFieldAnyV(table, *f);
        // An empty vector has no element to misread, and FlatBuffers does not align it.
        if (wide_element(*t) && v->size() > 0 && (reinterpret_cast<std::uintptr_t>(v->Data()) & 7u) != 0) return false;
        if (is_table(t->element(), t->index()) && needs(t->index()))
          for (flatbuffers::uoffset_t i = 0; i < v->size(); ++i)
            if (!check(t->index(), *flatbuffers::GetAnyVectorElemPointer<const flatbuffers::Table>(v, i))) return false;
      } else if (is_table(t->base_type(), t->index()) && needs(t->index())) {
        if (!check(t->index(), *flatbuffers::GetFieldT(table, *f))) return false;
      }
    }
    return true;
  }

 private:
  bool is_table(reflection::BaseType bt, int index) const {
    return bt == reflection::Obj && !s_.objects()->Get(index)->is_struct();
  }

  bool wide_element(const reflection::Type& t) const {
    if (t.element() == reflection::Obj) {
      const auto* o = s_.objects()->Get(t.index());
      return o->is_struct() && o->minalign() >= 8;
    }
    return flatbuffers::GetTypeSize(t.element()) >= 8;
  }

  bool compute(int index) {
    if (needs_[index] >= 0) return needs_[index] == 1;
    needs_[index] = 0;  // provisional: breaks recursion through recursive types
    bool n = false;
    for (const auto* f : *s_.objects()->Get(index)->fields()) {
      const auto* t = f->type();
      if (t->base_type() == reflection::Vector) {
        n |= wide_element(*t);
        if (is_table(t->element(), t->index())) n |= compute(t->index());
      } else if (is_table(t->base_type(), t->index())) {
        n |= compute(t->index());
      }
    }
    needs_[index] = n ? 1 : 0;
    return n;
  }

  const reflection::Schema& s_;
  std::vector<int> needs_;
};

const AlignmentPlan& alignment_plan() {
  static const AlignmentPlan plan(reflection_schema());
  return plan;
}

int object_index(const reflection::Object* obj) {
  if (!obj) return -1;
  const auto* objects = reflection_schema_ptr()->objects();
  for (flatbuffers::uoffset_t i = 0; i < objects->size(); ++i)
    if (objects->Get(i) == obj) return static_cast<int>(i);
  return -1;
}
}  // namespace

namespace detail {
int alignment_check_index(std::string_view type_name) {
  const int index = object_index(find_type(type_name));
  return index >= 0 && alignment_plan().needs(index) ? index : -1;
}

bool vectors_aligned(int check_index, const std::uint8_t* data) {
  return alignment_plan().check(check_index, *flatbuffers::GetAnyRoot(data));
}
}  // namespace detail

const reflection::Schema& reflection_schema() {
  static const reflection::Schema& s = load_schema();
  return s;
}

const reflection::Object* find_type(std::string_view name) {
  const auto& s = reflection_schema();
  std::string full(name);
  if (!name.starts_with(kNamespace)) full = std::string(kNamespace) + full;
  // Binary search over the schema's objects (sorted by name). Vector::LookupByKey does the same but,
  // inlined at -O1 under the sanitizers, GCC 12 reports a false -Wstringop-overread in its strcmp.
  const auto* objects = s.objects();
  flatbuffers::uoffset_t lo = 0, hi = objects->size();
  while (lo < hi) {
    const flatbuffers::uoffset_t mid = lo + (hi - lo) / 2;
    const reflection::Object* obj = objects->Get(mid);
    const int order = obj->name()->string_view().compare(full);
    if (order == 0) return obj->is_struct() ? nullptr : obj;
    if (order < 0)
      lo = mid + 1;
    else
      hi = mid;
  }
  return nullptr;
}

std::optional<std::string> qualify_type_name(std::string_view name) {
  const auto* obj = find_type(name);
  if (!obj) return std::nullopt;
  return obj->name()->str();
}

const std::vector<std::string>& message_type_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto* obj : *reflection_schema().objects())
      if (!obj->is_struct()) out.push_back(obj->name()->str());
    std::sort(out.begin(), out.end());
    return out;
  }();
  return names;
}

std::uint64_t schema_hash(std::string_view type_name) {
  static std::mutex mu;
  static std::map<std::string, std::uint64_t, std::less<>> cache;
  std::lock_guard lock(mu);
  if (auto it = cache.find(type_name); it != cache.end()) return it->second;
  const auto* obj = find_type(type_name);
  std::uint64_t h = 0;
  if (obj) {
    h = Hasher(reflection_schema()).object(object_index(obj));
    if (h == 0) h = 1;  // 0 is reserved for "unknown"
  }
  cache.emplace(std::string(type_name), h);
  return h;
}

bool verify_by_name(std::string_view type_name, const std::uint8_t* data, std::size_t size) {
  const auto* obj = find_type(type_name);
  if (!obj || data == nullptr || size < sizeof(flatbuffers::uoffset_t) || aligned_copy_needed(data)) return false;
  if (!flatbuffers::Verify(reflection_schema(), *obj, data, size, 64, 1'000'000)) return false;
  const int check = detail::alignment_check_index(type_name);
  return check < 0 || detail::vectors_aligned(check, data);
}

std::string schema_text(std::string_view type_name) {
  const auto* obj = find_type(type_name);
  if (!obj) return {};
  std::vector<std::string_view> order;
  collect_family(family_of(*obj), order);
  std::string out;
  for (auto fam : order) {
    out += "// ---- ";
    out += fam;
    out += ".fbs\n";
    out += family_text(fam);
    if (!out.ends_with('\n')) out += '\n';
  }
  return out;
}

}  // namespace fires::msgs
