#pragma once

// A review project (the SQLite file flue-review and `flue project` share) as
// the jobs see it: opening it, the wall it names, its defects as planning
// targets, and the chimney geometry a reinspection of it flies in. The command
// line and the GUI call these, so both plan the same project the same way.

#include <memory>
#include <string>
#include <vector>

#include "io/chimney_geometry.h"
#include "io/project_db.h"
#include "io/wall_file.h"
#include "planning/reinspection.h"

namespace flue::pipeline {

// True when `path` is an SQLite file (a review project rather than a
// defects.json).
bool IsProjectDatabase(const std::string& path);

// An existing project; flue::InputError saying how to create one when there is
// none (ProjectDatabase itself would create it).
std::unique_ptr<io::ProjectDatabase> OpenProject(
    const std::string& path, io::ProjectAccess access = io::ProjectAccess::kReadWrite);
// The wall a project names; flue::InputError saying how to set one.
io::WallImageGrid ProjectWall(const io::ProjectDatabase& db, const std::string& project_path);

// The project's defects (not removed, those `filter` shows) as planning
// targets: positions on the fitted wall in the wall's chimney frame, with the
// chosen inspection pose where there is one. flue::InputError when the project
// names no wall or has no such defects. Reads the project without writing.
std::vector<plan::DefectTarget> DefectTargets(const std::string& project_path,
                                              const io::DefectFilter& filter = {});
std::vector<plan::DefectTarget> DefectTargets(const io::WallImageGrid& wall,
                                              const std::vector<io::DefectRecord>& defects);

// The chimney of the wall's fitted axis: as high as the wall, its inradius at
// the floor and the top from the fitted radius. For an octagonal section the
// fitted (round) radius is the panels' mean distance from the axis, which is
// larger than their inradius by the octagon's mean-to-inradius ratio.
io::ChimneyGeometry ChimneyFromWall(const io::WallImageGrid& wall, io::ChimneySection section);

}  // namespace flue::pipeline
