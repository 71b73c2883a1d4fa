// Scene-test helper: a scene YAML that must be rejected with an InputError naming every part.
#pragma once

#include "../core/test_util.hpp"
#include "pitlab/scenes/scene.hpp"

namespace pitlab::test {

inline void expect_scene_error(const TempDir& dir, const std::string& yaml, std::initializer_list<std::string> parts) {
  SCOPED_TRACE(yaml);
  write_file(dir / "scene.yaml", yaml);
  for (const std::string& part : parts) {
    PITLAB_EXPECT_INPUT_ERROR(scenes::build_scene(scenes::load_scene(dir / "scene.yaml")), part);
  }
}

}  // namespace pitlab::test
