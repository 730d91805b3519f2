#pragma once

// The parts of a COLMAP database (SQLite, schema of COLMAP 3.x) that a run with
// known poses needs: the image ids COLMAP chose (not in name order), the
// cameras it created, replacing their parameters with the calibration, and
// counts to check a stage's result (keypoints per image, verified pairs).

#include <cstdint>
#include <string>
#include <vector>

#include "io/camera.h"
#include "io/colmap_model.h"

struct sqlite3;

namespace flue::io {

struct ColmapDatabaseImage {
  std::int64_t id = 0;
  std::string name;  // relative to the image folder, '/'-separated
  std::int64_t camera_id = 0;
  std::int64_t keypoints = 0;  // rows of its keypoints entry; 0 when it has none
};

struct ColmapDatabaseCamera {
  std::int64_t id = 0;
  ColmapCamera camera;
};

class ColmapDatabase {
 public:
  // Opens an existing database. flue::IoError when it cannot be opened,
  // flue::InputError when it has no COLMAP images/cameras tables.
  explicit ColmapDatabase(const std::string& path);
  ColmapDatabase(const ColmapDatabase&) = delete;
  ColmapDatabase& operator=(const ColmapDatabase&) = delete;
  ~ColmapDatabase();

  std::vector<ColmapDatabaseImage> Images() const;  // by id
  std::vector<ColmapDatabaseCamera> Cameras() const;
  // Replaces a camera's model and parameters (and marks the focal length as
  // known). flue::InputError for an id that is not there.
  void SetCamera(std::int64_t camera_id, const Camera& camera);
  // Image pairs with at least one geometrically verified match.
  std::int64_t VerifiedPairs() const;

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

// COLMAP's pair id of two image ids (colmap/base/database.cc ImagePairToPairId).
std::int64_t ColmapPairId(std::int64_t image_id1, std::int64_t image_id2);

}  // namespace flue::io
