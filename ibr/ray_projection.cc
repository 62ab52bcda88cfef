#include "ibr/ray_projection.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "ibr/ray_projection.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace ibr {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;

// a.x b.x + a.y b.y + a.z b.z, as Dot sums it.
V Dot3(const V a[3], const double b[3]) {
  const D d;
  return hn::Add(hn::Add(hn::Mul(a[0], hn::Set(d, b[0])), hn::Mul(a[1], hn::Set(d, b[1]))),
                 hn::Mul(a[2], hn::Set(d, b[2])));
}

// ClipToBox: the slab method, an axis the ray is parallel to kept out or passed over.
M ClipToBox(const RayProjection& p, const V dir[3], V* a, V* b) {
  const D d;
  M enters = hn::Eq(hn::Zero(d), hn::Zero(d));
  *a = hn::Zero(d), *b = hn::Set(d, 1e300);
  for (int i = 0; i < 3; ++i) {
    const M parallel = hn::Eq(dir[i], hn::Zero(d));
    if (p.eye[i] < p.lo[i] || p.eye[i] > p.hi[i]) enters = hn::AndNot(parallel, enters);
    const V inv = hn::Div(hn::Set(d, 1.0), dir[i]);
    const V t0 = hn::Mul(hn::Set(d, p.lo[i] - p.eye[i]), inv);
    const V t1 = hn::Mul(hn::Set(d, p.hi[i] - p.eye[i]), inv);
    const M swap = hn::Gt(t0, t1);
    const V nearT = hn::IfThenElse(swap, t1, t0), farT = hn::IfThenElse(swap, t0, t1);
    *a = hn::IfThenElse(parallel, *a, hn::IfThenElse(hn::Lt(*a, nearT), nearT, *a));
    *b = hn::IfThenElse(parallel, *b, hn::IfThenElse(hn::Lt(farT, *b), farT, *b));
  }
  return hn::And(enters, hn::Lt(*a, *b));
}

// Camera::Project of eye + t dir into the reference: false lanes where it is not in front.
M Project(const RayProjection& p, const V dir[3], V t, V* px, V* py) {
  const D d;
  V v[3];
  for (int i = 0; i < 3; ++i)
    v[i] = hn::Sub(hn::Add(hn::Set(d, p.eye[i]), hn::Mul(t, dir[i])), hn::Set(d, p.refEye[i]));
  const V z = Dot3(v, p.refForward);
  const V ndcX = hn::Div(Dot3(v, p.refRight), hn::Mul(z, hn::Set(d, p.tanHalfFovX)));
  const V ndcY = hn::Div(Dot3(v, p.refUp), hn::Mul(z, hn::Set(d, p.tanHalfFovY)));
  const V half = hn::Set(d, 0.5), one = hn::Set(d, 1.0);
  *px = hn::Mul(hn::Mul(hn::Add(ndcX, one), half), hn::Set(d, p.refWidth));
  *py = hn::Mul(hn::Mul(hn::Sub(one, ndcY), half), hn::Set(d, p.refHeight));
  return hn::Gt(z, hn::Zero(d));
}

// ClipToImage (Liang-Barsky) of (xa, ya) -> (xb, yb) to [0, w] x [0, h], s from 0 to 1.
M ClipToImage(const RayProjection& p, V xa, V ya, V xb, V yb, V* s0, V* s1) {
  const D d;
  const V dx = hn::Sub(xb, xa), dy = hn::Sub(yb, ya), zero = hn::Zero(d);
  const V pk[4] = {hn::Neg(dx), dx, hn::Neg(dy), dy};
  const V qk[4] = {xa, hn::Sub(hn::Set(d, p.refWidth), xa), ya,
                   hn::Sub(hn::Set(d, p.refHeight), ya)};
  *s0 = zero, *s1 = hn::Set(d, 1.0);
  // As the one-ray form: a non-finite end (an overflowed projection) is no segment.
  M ok = hn::And(hn::And(hn::IsFinite(xa), hn::IsFinite(ya)),
                 hn::And(hn::IsFinite(xb), hn::IsFinite(yb)));
  for (int i = 0; i < 4; ++i) {
    const M flat = hn::Eq(pk[i], zero), entering = hn::Lt(pk[i], zero);
    const M leaving = hn::Not(hn::Or(flat, entering));
    const V r = hn::Div(qk[i], pk[i]);
    M fail = hn::And(flat, hn::Lt(qk[i], zero));
    fail = hn::Or(fail, hn::And(entering, hn::Gt(r, *s1)));
    fail = hn::Or(fail, hn::And(leaving, hn::Lt(r, *s0)));
    *s0 = hn::IfThenElse(hn::And(entering, hn::Gt(r, *s0)), r, *s0);
    *s1 = hn::IfThenElse(hn::And(leaving, hn::Lt(r, *s1)), r, *s1);
    ok = hn::AndNot(fail, ok);
  }
  return hn::And(ok, hn::Le(*s0, *s1));
}

void ProjectRowLanes(const RayProjection& p, size_t n, ProjectedRow* o) {
  const D d;
  const V zE = hn::Set(d, p.zE), one = hn::Set(d, 1.0), zero = hn::Zero(d);
  for (size_t x = 0; x < n; x += hn::Lanes(d)) {
    V dir[3];
    for (int i = 0; i < 3; ++i)
      dir[i] = hn::Add(hn::LoadU(d, p.column[i] + x), hn::Set(d, p.row[i]));
    V tA, tB;
    const M enters = ClipToBox(p, dir, &tA, &tB);
    // The front of the reference camera: its depth along the ray is affine in t.
    const V zD = Dot3(dir, p.refForward);
    const V c = hn::Div(hn::Sub(hn::Set(d, p.nearDepth), zE), zD);
    const M pos = hn::Gt(zD, zero), neg = hn::Lt(zD, zero);
    V ta = hn::IfThenElse(pos, hn::IfThenElse(hn::Lt(tA, c), c, tA), tA);
    const V tb = hn::IfThenElse(neg, hn::IfThenElse(hn::Lt(c, tB), c, tB), tB);
    if (p.zE <= p.nearDepth) ta = hn::IfThenElse(hn::Not(hn::Or(pos, neg)), hn::Add(tb, one), ta);
    M walk = hn::And(hn::Not(hn::Gt(ta, tA)), hn::Lt(ta, tb));
    V xa, ya, xb, yb, s0, s1;
    walk = hn::And(walk, Project(p, dir, ta, &xa, &ya));
    walk = hn::And(walk, Project(p, dir, tb, &xb, &yb));
    walk = hn::And(walk, ClipToImage(p, xa, ya, xb, yb, &s0, &s1));
    walk = hn::And(walk, hn::Not(hn::Gt(s0, zero)));
    const V decision = hn::IfThenElse(enters, hn::IfThenElse(walk, zero, hn::Set(d, 2.0)), one);
    hn::StoreU(decision, d, o->decision.data() + x);
    hn::StoreU(tA, d, o->tA.data() + x), hn::StoreU(tB, d, o->tB.data() + x);
    hn::StoreU(ta, d, o->ta.data() + x), hn::StoreU(tb, d, o->tb.data() + x);
    hn::StoreU(zD, d, o->zD.data() + x);
    hn::StoreU(xa, d, o->xa.data() + x), hn::StoreU(ya, d, o->ya.data() + x);
    hn::StoreU(xb, d, o->xb.data() + x), hn::StoreU(yb, d, o->yb.data() + x);
    hn::StoreU(s0, d, o->s0.data() + x), hn::StoreU(s1, d, o->s1.data() + x);
    hn::StoreU(hn::Div(one, hn::Add(zE, hn::Mul(ta, zD))), d, o->invZa.data() + x);
    hn::StoreU(hn::Div(one, hn::Add(zE, hn::Mul(tb, zD))), d, o->invZb.data() + x);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace ibr
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace ibr {

HWY_EXPORT(ProjectRowLanes);

void ProjectedRow::Resize(size_t n) {
  for (auto* v : {&decision, &tA, &tB, &ta, &tb, &zD, &xa, &ya, &xb, &yb, &s0, &s1, &invZa, &invZb})
    v->resize(n);
}

void ProjectRow(const RayProjection& p, size_t n, ProjectedRow* out) {
  out->Resize(n);
  HWY_DYNAMIC_DISPATCH(ProjectRowLanes)(p, n, out);
}

}  // namespace ibr
#endif
