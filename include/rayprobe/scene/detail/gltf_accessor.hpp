#pragma once
/// \file scene/detail/gltf_accessor.hpp
/// Bounds-checked reading of glTF accessors, sparse ones included: every offset, stride and count
/// is checked against the buffer view and the buffer before a byte is read, so a malformed file
/// gives an error naming the mesh and primitive instead of an out-of-bounds read.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "../../probe/error.hpp"

namespace rayprobe::scene::detail {

/// Throws the glTF parse error `message` for file `path`.
[[noreturn]] inline void gltf_fail(const std::string& path, const std::string& message) {
  location where;
  where.file = path;
  RAYPROBE_THROW(parse_error("rayprobe.gltf", message, where));
}

/// Throws the parse error for tinygltf's `message`, with the JSON line and column when the message
/// gives them ("… at line 12, column 7: …").
[[noreturn]] inline void gltf_fail_loader(const std::string& path, const std::string& message) {
  location where;
  where.file = path;
  const std::size_t at = message.find("at line ");
  if (at != std::string::npos) {
    std::uint64_t line = 0, column = 0;
    std::size_t i = at + 8;
    while (i < message.size() && message[i] >= '0' && message[i] <= '9' && line < 1000000000000)
      line = line * 10 + static_cast<std::uint64_t>(message[i++] - '0');
    if (message.compare(i, 9, ", column ") == 0) {
      i += 9;
      while (i < message.size() && message[i] >= '0' && message[i] <= '9' && column < 1000000000000)
        column = column * 10 + static_cast<std::uint64_t>(message[i++] - '0');
    }
    where.line = line;
    where.column = line != 0 ? column : 0;
  }
  RAYPROBE_THROW(parse_error("rayprobe.gltf", message, where));
}

/// Bytes per component of a glTF component type, 0 for an unknown type.
inline std::size_t gltf_component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE:
      return 8;
    default:
      return 0;
  }
}

/// Components per element of a glTF accessor type (SCALAR 1 … MAT4 16), 0 for an unknown type.
inline int gltf_component_count(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

/// Decodes one component at `p` as a double, applying glTF's normalisation rules when asked.
inline double gltf_decode_component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      std::uint8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? v / 255.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

/// The elements of one accessor, `components` doubles per element, in order.
struct gltf_values {
  std::size_t count = 0;
  int components = 0;
  std::vector<double> values;
};

/// Reads `count` elements of `ncomp` components of `component_type` from buffer view `view`,
/// starting `offset` bytes into it, `stride` bytes apart (0: the view's stride, or tightly
/// packed), into `out` (resized to count·ncomp only once every bound is checked, so a huge count
/// in a small file allocates nothing). `what` and `label` (e.g. "accessor 3") start the
/// messages. Non-finite values are an error.
inline void gltf_read_elements(const tinygltf::Model& model, int view, std::size_t offset,
                               bool use_view_stride, std::size_t count, int component_type,
                               int ncomp, bool normalized, const std::string& what,
                               const std::string& label, const std::string& path,
                               std::vector<double>& out) {
  out.clear();
  if (count == 0) return;
  const std::size_t comp_size = gltf_component_size(component_type);
  if (view < 0 || static_cast<std::size_t>(view) >= model.bufferViews.size())
    gltf_fail(path, what + ": " + label + " refers to buffer view " + std::to_string(view) +
                        ", which does not exist");
  const tinygltf::BufferView& bv = model.bufferViews[static_cast<std::size_t>(view)];
  const std::string bv_name = "buffer view " + std::to_string(view);
  if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= model.buffers.size())
    gltf_fail(path, what + ": " + bv_name + " refers to buffer " + std::to_string(bv.buffer) +
                        ", which does not exist");
  const std::vector<unsigned char>& data = model.buffers[static_cast<std::size_t>(bv.buffer)].data;
  if (bv.byteLength > data.size() || bv.byteOffset > data.size() - bv.byteLength)
    gltf_fail(path, what + ": " + bv_name + " (offset " + std::to_string(bv.byteOffset) +
                        ", length " + std::to_string(bv.byteLength) +
                        ") extends past the end of buffer " + std::to_string(bv.buffer) + " (" +
                        std::to_string(data.size()) + " bytes)");

  const std::size_t elem = comp_size * static_cast<std::size_t>(ncomp);
  const std::size_t stride = use_view_stride && bv.byteStride != 0 ? bv.byteStride : elem;
  if (stride < elem)
    gltf_fail(path, what + ": " + bv_name + " has byte stride " + std::to_string(stride) +
                        ", smaller than the element size " + std::to_string(elem) + " of " + label);
  // bytes needed = offset + (count-1)·stride + elem, computed without overflow
  const std::size_t limit = bv.byteLength;
  bool fits = offset <= limit && elem <= limit - offset;
  if (fits) fits = (count - 1) <= (limit - offset - elem) / stride;
  if (!fits)
    gltf_fail(path, what + ": " + label + " (" + std::to_string(count) + " elements of " +
                        std::to_string(elem) + " bytes, stride " + std::to_string(stride) +
                        ", offset " + std::to_string(offset) + ") does not fit in " + bv_name +
                        " (" + std::to_string(bv.byteLength) + " bytes)");

  out.resize(count * static_cast<std::size_t>(ncomp));  // at most one value per byte of the view
  const unsigned char* base = data.data() + bv.byteOffset + offset;
  for (std::size_t i = 0; i < count; ++i) {
    const unsigned char* e = base + i * stride;
    for (int c = 0; c < ncomp; ++c) {
      const double v = gltf_decode_component(e + static_cast<std::size_t>(c) * comp_size,
                                             component_type, normalized);
      if (!std::isfinite(v))
        gltf_fail(path, what + ": " + label + " element " + std::to_string(i) +
                            " is not a finite number");
      out[i * static_cast<std::size_t>(ncomp) + static_cast<std::size_t>(c)] = v;
    }
  }
}

/// Most elements × components an accessor without a buffer view (all zeros, perhaps with sparse
/// substitutes) may have: its size is not bounded by the file's.
inline constexpr std::size_t gltf_max_unbacked_values = std::size_t(1) << 24;

/// Reads accessor `index` of `model`, which must have `components` components per element
/// (3 for VEC3, 1 for SCALAR), sparse substitution applied. `what` names the use, e.g.
/// "mesh 'Box' (0) primitive 0 POSITION", and starts every error message. With
/// `integers_only`, only the unsigned integer component types of glTF indices are accepted.
inline gltf_values gltf_read_accessor(const tinygltf::Model& model, int index, int components,
                                      bool integers_only, const std::string& what,
                                      const std::string& path) {
  const std::string acc_name = "accessor " + std::to_string(index);
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size())
    gltf_fail(path, what + ": " + acc_name + " does not exist (the file has " +
                        std::to_string(model.accessors.size()) + " accessors)");
  const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(index)];
  if (gltf_component_size(a.componentType) == 0)
    gltf_fail(path, what + ": " + acc_name + " has unknown component type " +
                        std::to_string(a.componentType));
  const auto is_index_type = [](int t) {
    return t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
           t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT || t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  };
  if (integers_only && !is_index_type(a.componentType))
    gltf_fail(path, what + ": " + acc_name + " has component type " +
                        std::to_string(a.componentType) +
                        ", expected an unsigned integer type for indices");
  const int ncomp = gltf_component_count(a.type);
  if (ncomp != components)
    gltf_fail(path, what + ": " + acc_name + " has " + std::to_string(ncomp) +
                        " components per element, expected " + std::to_string(components));

  gltf_values out;
  out.components = components;
  out.count = a.count;
  if (a.count == 0) return out;
  const auto nc = static_cast<std::size_t>(ncomp);
  if (a.bufferView < 0) {
    if (!a.sparse.isSparse)
      gltf_fail(path, what + ": " + acc_name + " has neither a buffer view nor sparse values");
    if (a.count > gltf_max_unbacked_values / nc)
      gltf_fail(path, what + ": " + acc_name + " has " + std::to_string(a.count) +
                          " elements without a buffer view, more than rayprobe reads (" +
                          std::to_string(gltf_max_unbacked_values / nc) + ")");
    out.values.assign(a.count * nc, 0.0);  // glTF: an accessor without a view is all zeros
  } else {
    gltf_read_elements(model, a.bufferView, a.byteOffset, true, a.count, a.componentType, ncomp,
                       a.normalized, what, acc_name, path, out.values);
  }

  if (a.sparse.isSparse) {
    const std::string sp_name = acc_name + " (sparse)";
    if (a.sparse.count < 0 || static_cast<std::size_t>(a.sparse.count) > a.count)
      gltf_fail(path, what + ": " + sp_name + " replaces " + std::to_string(a.sparse.count) +
                          " of " + std::to_string(a.count) + " elements");
    const auto n = static_cast<std::size_t>(a.sparse.count);
    if (!is_index_type(a.sparse.indices.componentType))
      gltf_fail(path, what + ": " + sp_name + " indices have component type " +
                          std::to_string(a.sparse.indices.componentType) +
                          ", expected an unsigned integer type");
    if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0)
      gltf_fail(path, what + ": " + sp_name + " has a negative byte offset");
    std::vector<double> idx, vals;
    gltf_read_elements(
        model, a.sparse.indices.bufferView, static_cast<std::size_t>(a.sparse.indices.byteOffset),
        false, n, a.sparse.indices.componentType, 1, false, what, sp_name + " indices", path, idx);
    gltf_read_elements(model, a.sparse.values.bufferView,
                       static_cast<std::size_t>(a.sparse.values.byteOffset), false, n,
                       a.componentType, ncomp, a.normalized, what, sp_name + " values", path, vals);
    for (std::size_t i = 0; i < n; ++i) {
      if (idx[i] >= static_cast<double>(a.count))
        gltf_fail(path, what + ": " + sp_name + " index " +
                            std::to_string(static_cast<std::uint64_t>(idx[i])) +
                            " is out of range (" + std::to_string(a.count) + " elements)");
      const auto at = static_cast<std::size_t>(idx[i]);
      for (std::size_t c = 0; c < nc; ++c) out.values[at * nc + c] = vals[i * nc + c];
    }
  }
  return out;
}

}  // namespace rayprobe::scene::detail
