#include "cutpoint/synth/scene.h"

#include <algorithm>

namespace cutpoint::synth {

void Scene::compact() {
  primitives.erase(std::remove_if(primitives.begin(), primitives.end(),
                                  [&](const Primitive& p) { return objects[p.object].removed; }),
                   primitives.end());
}

}  // namespace cutpoint::synth
