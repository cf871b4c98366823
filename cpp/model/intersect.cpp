// Reference-arithmetic instantiations of the datapath, compiled once.
#include "model/intersect.hpp"

namespace trisect::model {

IuResult intersect_ref(const Ray& ray, const Tri& tri) { return intersect<fp::RefArith>(ray, tri); }
IuResult intersect_folded_ref(const Ray& ray, const Tri& tri) {
  return intersect_folded<fp::RefArith>(ray, tri);
}
CullResult cull_ref(const Frustum& f, const Box& box) { return cull<fp::RefArith>(f, box); }

}  // namespace trisect::model
