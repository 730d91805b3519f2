#pragma once

// flue-review's GL textures: one uploaded image, and the cache of the wall's
// Deep Zoom tiles. The cache drops the least recently used tile beyond its
// capacity, so memory stays bounded however large the pyramid.

#include <cstddef>
#include <list>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>

#include <opencv2/core.hpp>

#include "app/review/gui_renderer.h"

namespace flue::review {

struct Texture {
  unsigned id = 0;  // 0: none
  int width = 0, height = 0;
};

Texture UploadTexture(GuiRenderer& renderer, const cv::Mat& bgr);
// Deletes the texture (when there is one and a renderer) and forgets it.
void ReleaseTexture(GuiRenderer* renderer, Texture& texture);

class TileCache {
 public:
  explicit TileCache(std::size_t capacity) : capacity_(capacity) {}
  ~TileCache() { Clear(); }
  TileCache(const TileCache&) = delete;
  TileCache& operator=(const TileCache&) = delete;

  // Where tiles are uploaded; set before the first Get, and Clear before it
  // goes (the textures are its).
  void set_renderer(GuiRenderer* renderer) { renderer_ = renderer; }
  void Clear();

  // The tile's texture: nullptr when it is not loaded and `may_load` is
  // false, or when it is missing. A tile that cannot be read is remembered as
  // missing and not read again.
  const Texture* Get(const std::string& path, bool may_load);
  bool IsMissing(const std::string& path) const { return missing_.contains(path); }
  const std::set<std::string>& missing() const { return missing_; }
  std::size_t loads() const { return loads_; }  // reads tried, missing ones too
  std::size_t size() const { return entries_.size(); }

 private:
  using Order = std::list<std::string>;  // most recent first
  std::size_t capacity_;
  GuiRenderer* renderer_ = nullptr;
  Order order_;
  std::unordered_map<std::string, std::pair<Texture, Order::iterator>> entries_;
  std::set<std::string> missing_;
  std::size_t loads_ = 0;
};

}  // namespace flue::review
