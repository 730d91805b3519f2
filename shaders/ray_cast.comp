#version 450 core
// The simulator's ray caster (simulation/chimney.cc, renderer.cc) per pixel:
// the same double-precision geometry and 64-bit lattice hashes as the CPU
// model, so both render the same chimney. GLSL has no double trigonometry:
// atan2, tan, cos and sin are taken in float (1e-7 rad, 0.2 um on the wall).
#extension GL_ARB_gpu_shader_int64 : require
layout(local_size_x = 8, local_size_y = 8) in;

// The chimney, formation and pose as doubles (indices: gl_ray_caster.cc), in
// uniform blocks: every invocation reads the same values, which llvmpipe then
// loads once for all lanes instead of gathering them from a storage buffer.
layout(std140, binding = 0) uniform Params { dvec4 PP[10]; };
#define P(i) PP[(i) >> 2][(i) & 3]
// Per defect 3 dvec4: type, theta_min, theta_max, z_min | z_max, depth, width,
// centre theta | centre z, id, first polyline point, point count.
const int kMaxDefects = 256;
layout(std140, binding = 1) uniform Defects { dvec4 DD[3 * kMaxDefects]; };
#define D(i) DD[(i) >> 2][(i) & 3]
layout(std430, binding = 2) readonly buffer Polylines { dvec2 L[]; };
layout(std430, binding = 3) readonly buffer Rays { vec4 R[]; };  // unit rays, camera frame
layout(std430, binding = 4) readonly buffer Gain { float G[]; };
layout(std430, binding = 5) buffer Image { vec4 I[]; };  // linear BGR, accumulated

uniform int width;
uniform ivec4 region;  // x, y, w, h
uniform int defect_count;
uniform int use_gain;
uniform float weight;

const double kPi = 3.14159265358979323846LF;
const double kTwoPi = 2.0LF * kPi;
const double kPanelAngle = kPi / 4.0LF;

// Parameter indices, as written by gl_ray_caster.cc.
#define OCTAGON (P(0) != 0.0LF)
#define INRADIUS_BOTTOM P(1)
#define INRADIUS_TOP P(2)
#define FULL_HEIGHT P(3)
#define Z_MIN P(4)
#define Z_MAX P(5)
#define OVALITY P(6)
#define OVALITY_ANGLE P(7)
#define STONEWORK (P(8) != 0.0LF)
#define ELEMENT_W P(9)
#define ELEMENT_H P(10)
#define JOINT P(11)
#define JOINT_DEPTH P(12)
#define SOOT (P(13) != 0.0LF)
#define HAS_LADDER (P(14) != 0.0LF)
#define LADDER_THETA P(15)
#define RUSTY_PANEL int(P(16))
#define DOOR_PANEL int(P(17))
#define PLAIN_WHITE (P(18) != 0.0LF)
#define GRAIN P(19)
#define MEAN_FACTOR P(20)
#define COS_OVALITY P(21)
#define SIN_OVALITY P(22)
#define LED_POWER P(23)
#define AMBIENT P(24)
// P[25..33]: world_from_cam rotation, column-major; P[34..36]: its translation.

int64_t FloorToInt(double x) {
  const int64_t i = int64_t(x);
  return i - (double(i) > x ? 1L : 0L);
}
double FastFloor(double x) { return double(FloorToInt(x)); }
double FastRound(double x) { return x < 0.0LF ? -FastFloor(-x + 0.5LF) : FastFloor(x + 0.5LF); }

uint64_t Mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15UL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9UL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebUL;
  return x ^ (x >> 31);
}
double Uniform(uint64_t h) { return double(h >> 11) * (1.0LF / 9007199254740992.0LF); }
double UniformAt(int64_t i, int64_t j, uint64_t salt) {
  const uint64_t key =
      uint64_t(i) * 0x9e3779b97f4a7c15UL ^ (uint64_t(j) + salt * 0xd1b54a32d192ed03UL) * 0xc2b2ae3d27d4eb4fUL;
  return Uniform(Mix(key));
}
double ValueNoise(double x, double y, uint64_t salt) {
  const int64_t ix = FloorToInt(x), iy = FloorToInt(y);
  const double tx = x - double(ix), ty = y - double(iy);
  const double sx = tx * tx * (3.0LF - 2.0LF * tx), sy = ty * ty * (3.0LF - 2.0LF * ty);
  const double a = UniformAt(ix, iy, salt), b = UniformAt(ix + 1L, iy, salt);
  const double c = UniformAt(ix, iy + 1L, salt), d = UniformAt(ix + 1L, iy + 1L, salt);
  return (a + (b - a) * sx) * (1.0LF - sy) + (c + (d - c) * sx) * sy;
}

const uint64_t kGrainSalt = 11UL, kTintSalt = 12UL, kBlotchSalt = 13UL, kSootSalt = 14UL,
               kRustSalt = 15UL;

double WrapAngle(double theta) { return theta - kTwoPi * FastFloor(theta / kTwoPi); }
double AngleDiff(double a, double b) { return WrapAngle(a - b + kPi) - kPi; }
double Atan2(double y, double x) { return double(atan(float(y), float(x))); }
double Grain(double amplitude, double arc, double z) {
  const double u = UniformAt(FloorToInt(arc * 500.0LF), FloorToInt(z * 500.0LF), kGrainSalt);
  return 1.0LF + amplitude * (u - 0.5LF);
}

double InRadius(double z) {
  return INRADIUS_BOTTOM + (INRADIUS_TOP - INRADIUS_BOTTOM) * z / FULL_HEIGHT;
}
double MeanRadius(double z) { return InRadius(z) * MEAN_FACTOR; }

double BaseRadiusXY(double x, double y, double z) {
  const double rho2 = x * x + y * y;
  double r = InRadius(z);
  if (OCTAGON) {
    const double kC = 0.70710678118654752LF;
    const double best = max(max(abs(x), abs(y)), max(abs(x + y) * kC, abs(x - y) * kC));
    r *= sqrt(rho2) / best;
  }
  if (OVALITY != 0.0LF && rho2 > 0.0LF)
    r *= 1.0LF + OVALITY * ((x * x - y * y) * COS_OVALITY + 2.0LF * x * y * SIN_OVALITY) / rho2;
  return r;
}

struct Sample {
  double depth;
  vec3 albedo;
};

Sample Masonry(double theta, double z) {
  const double zl = z - Z_MIN;
  const double arc = theta * MeanRadius(z);
  Sample s = Sample(0.0LF, vec3(0.0));
  const vec3 mortar = vec3(0.72, 0.70, 0.64);
  const double row_h = ELEMENT_H + JOINT;
  const int64_t row = FloorToInt(zl / row_h);
  const double local_z = zl - double(row) * row_h;
  if (STONEWORK) {
    const int panel = int(FastRound(theta / kPanelAngle)) & 7;  // theta >= 0
    const double t = InRadius(z) * double(tan(float(theta - FastRound(theta / kPanelAngle) * kPanelAngle)));
    if (panel == RUSTY_PANEL) {
      s.albedo = vec3(0.48, 0.26, 0.13) *
                 float(((0.6LF + 0.5LF * ValueNoise(t / 0.08LF, z / 0.08LF, kRustSalt)) *
                              Grain(GRAIN, arc, z)));
      return s;
    }
    if (panel == DOOR_PANEL && abs(t) < 0.46LF && zl < 2.01LF) {
      const bool gap = abs(t) > 0.45LF || zl > 2.0LF;
      s.depth = gap ? 0.05LF : 0.03LF;
      s.albedo = gap ? vec3(0.1, 0.1, 0.1)
                     : vec3(0.30, 0.31, 0.33) * float((Grain(GRAIN, arc, z)));
      return s;
    }
    const double pitch = ELEMENT_W + JOINT;
    const double shifted = t + 10.0LF * pitch + ((row & 1L) != 0L ? pitch / 2.0LF : 0.0LF);
    const int64_t col = FloorToInt(shifted / pitch);
    if (shifted - double(col) * pitch < JOINT || local_z < JOINT) {
      s.depth = JOINT_DEPTH;
      s.albedo = mortar * float((Grain(GRAIN, arc, z)));
      return s;
    }
    const double tint = 0.8LF + 0.3LF * UniformAt(int64_t(panel) * 1000L + row, col, kTintSalt);
    const double blotch = 0.85LF + 0.3LF * ValueNoise(t / 0.15LF, z / 0.15LF, kBlotchSalt + uint64_t(panel));
    s.albedo = vec3(0.60, 0.57, 0.50) * float((tint * blotch * Grain(GRAIN, arc, z)));
    return s;
  }
  // Bricks in running bond; a whole number of bricks per course.
  const double r_course = InRadius(Z_MIN + (double(row) + 0.5LF) * row_h);
  const int64_t n = max(8L, FloorToInt(kTwoPi * r_course / (ELEMENT_W + JOINT) + 0.5LF));
  const double angular = kTwoPi / double(n);
  const double shifted = theta + ((row & 1L) != 0L ? angular / 2.0LF : 0.0LF);
  const int64_t brick = FloorToInt(shifted / angular);
  if ((shifted - double(brick) * angular) * r_course < JOINT || local_z < JOINT) {
    s.depth = JOINT_DEPTH;
    s.albedo = mortar * float((Grain(GRAIN, arc, z)));
    return s;
  }
  const double tint = 0.75LF + 0.35LF * UniformAt(row, brick % n, kTintSalt);
  s.albedo = vec3(0.55, 0.25, 0.17) * float((tint * Grain(GRAIN, arc, z)));
  return s;
}

double DistanceToPolyline(dvec2 p, int first, int count) {
  double best = 1e9LF;
  for (int i = first + 1; i < first + count; ++i) {
    const dvec2 ab = L[i] - L[i - 1];
    const double t = clamp(dot(p - L[i - 1], ab) / dot(ab, ab), 0.0LF, 1.0LF);
    best = min(best, length(L[i - 1] + t * ab - p));
  }
  return best;
}

Sample Surface(double theta, double z) {
  theta = WrapAngle(theta);
  if (PLAIN_WHITE) return Sample(0.0LF, vec3(0.8, 0.8, 0.8));
  Sample s = Masonry(theta, z);
  const double radius = MeanRadius(z);
  if (SOOT) {
    const double amount = min(1.0LF, 0.3LF + (z - Z_MIN) / 8.0LF);
    s.albedo *= float((1.0LF - 0.55LF * amount * ValueNoise(theta * radius / 0.8LF, z / 0.8LF, kSootSalt)));
  }
  if (HAS_LADDER) {
    const double ds = AngleDiff(theta, LADDER_THETA) * radius;
    const bool rail = abs(abs(ds) - 0.2LF) < 0.02LF;
    const double zl = z - Z_MIN;
    const bool rung = abs(ds) < 0.2LF && zl - 0.3LF * FastFloor(zl / 0.3LF) < 0.025LF;
    if (rail || rung) {
      s.depth = rail ? -0.10LF : -0.08LF;
      s.albedo = vec3(0.33, 0.34, 0.36) * float((Grain(GRAIN, theta * radius, z)));
      return s;
    }
  }
  for (int k = 0; k < defect_count; ++k) {
    const int b = 12 * k;
    const int type = int(D(b));
    const double theta_min = D(b + 1), theta_max = D(b + 2), z_min = D(b + 3), z_max = D(b + 4);
    double t = theta;
    if (t > theta_max) t -= kTwoPi;
    if (t < theta_min) t += kTwoPi;
    if (t < theta_min || t > theta_max || z < z_min || z > z_max) continue;
    const dvec2 at = dvec2(t * radius, z);
    if (type == 0) {  // crack
      if (DistanceToPolyline(at, int(D(b + 10)), int(D(b + 11))) < D(b + 6) / 2.0LF) {
        s.depth += D(b + 5);
        s.albedo *= float((0.25));
      }
    } else if (type == 1) {  // missing brick
      s.depth = D(b + 5);
      s.albedo = vec3(0.35, 0.30, 0.27) * float((Grain(GRAIN, at.x, z)));
    } else {  // spalling
      const double ea = (theta_max - theta_min) / 2.0LF, ez = (z_max - z_min) / 2.0LF;
      const double qa = (t - D(b + 7)) / ea, qz = (z - D(b + 8)) / ez;
      if (qa * qa + qz * qz < 1.0LF) {
        s.depth = D(b + 5) * (0.6LF + 0.4LF * ValueNoise(at.x / 0.02LF, z / 0.02LF, uint64_t(int64_t(D(b + 9)))));
        s.albedo = vec3(0.78, 0.72, 0.64) * float((Grain(GRAIN, at.x, z)));
      }
    }
  }
  return s;
}

// Radiance along one ray, or -1 in .x when it leaves through the top or bottom.
dvec3 Shade(dvec3 o, dvec3 d) {
  const double a = d.x * d.x + d.y * d.y;
  if (a < 1e-12LF) return dvec3(0.0LF);
  const double b = 2.0LF * (o.x * d.x + o.y * d.y);
  const double c0 = o.x * o.x + o.y * o.y;
  double s0;
  {
    const double r = MeanRadius(clamp(o.z, Z_MIN, Z_MAX));
    const double disc = b * b - 4.0LF * a * (c0 - r * r);
    s0 = disc < 0.0LF ? -1.0LF : (-b + sqrt(disc)) / (2.0LF * a);
  }
  if (s0 < 0.0LF) return dvec3(0.0LF);
  dvec3 p = o + s0 * d;
  double radius_there = BaseRadiusXY(p.x, p.y, p.z);
  double g0 = sqrt(p.x * p.x + p.y * p.y) - radius_there;
  double s1;
  {
    const double disc = b * b - 4.0LF * a * (c0 - radius_there * radius_there);
    s1 = disc < 0.0LF ? -1.0LF : (-b + sqrt(disc)) / (2.0LF * a);
  }
  if (s1 < 0.0LF || s1 == s0) s1 = s0 + 0.01LF;
  p = o + s1 * d;
  radius_there = BaseRadiusXY(p.x, p.y, p.z);
  double g1 = sqrt(p.x * p.x + p.y * p.y) - radius_there;
  for (int i = 0; i < 12 && abs(g1) > 1e-8LF && g1 != g0; ++i) {
    const double s2 = s1 - g1 * (s1 - s0) / (g1 - g0);
    s0 = s1;
    g0 = g1;
    s1 = s2;
    p = o + s1 * d;
    radius_there = BaseRadiusXY(p.x, p.y, p.z);
    g1 = sqrt(p.x * p.x + p.y * p.y) - radius_there;
  }
  const double s_base = s1;
  p = o + s_base * d;
  double theta = WrapAngle(Atan2(p.y, p.x));
  dvec3 normal;
  if (OCTAGON) {
    const double centre = FastRound(theta / kPanelAngle) * kPanelAngle;
    normal = -dvec3(double(cos(float(centre))), double(sin(float(centre))), 0.0LF);
  } else {
    normal = -normalize(dvec3(p.x, p.y, 0.0LF));
  }
  const double slope = max(0.2LF, g1 != g0 ? (g1 - g0) / (s1 - s0) : abs(dot(d, normal)));
  Sample at_hit = Surface(theta, p.z);
  if (at_hit.depth != 0.0LF) {
    const double s_moved = s_base + at_hit.depth / slope;
    const dvec3 moved = o + s_moved * d;
    const double theta_moved = WrapAngle(Atan2(moved.y, moved.x));
    const Sample there = Surface(theta_moved, moved.z);
    if (there.depth == at_hit.depth) {
      p = moved;
      at_hit = there;
    } else {
      double lo = min(s_base, s_moved), hi = max(s_base, s_moved);
      {
        const dvec3 q = o + hi * d;
        at_hit = Surface(WrapAngle(Atan2(q.y, q.x)), q.z);
      }
      for (int i = 0; i < 10; ++i) {
        const double mid = 0.5LF * (lo + hi);
        const dvec3 q = o + mid * d;
        const Sample at_mid = Surface(WrapAngle(Atan2(q.y, q.x)), q.z);
        if (sqrt(q.x * q.x + q.y * q.y) - BaseRadiusXY(q.x, q.y, q.z) - at_mid.depth < 0.0LF) {
          lo = mid;
        } else {
          hi = mid;
          at_hit = at_mid;
        }
      }
      p = o + hi * d;
    }
  }
  const double range = dot(p - o, d);
  if (p.z < Z_MIN || p.z > Z_MAX || range <= 0.0LF) return dvec3(0.0LF);
  const double cos_incidence = abs(dot(d, normal));
  const double e = LED_POWER * cos_incidence / (range * range) + AMBIENT;
  return dvec3(at_hit.albedo * float(e));
}

void main() {
  const ivec2 px = ivec2(gl_GlobalInvocationID.xy) + region.xy;
  if (gl_GlobalInvocationID.x >= uint(region.z) || gl_GlobalInvocationID.y >= uint(region.w)) return;
  const int index = px.y * width + px.x;
  const dmat3 rotation = dmat3(P(25), P(26), P(27), P(28), P(29), P(30), P(31), P(32), P(33));
  const dvec3 origin = dvec3(P(34), P(35), P(36));
  const vec3 ray = R[index].xyz;
  const vec3 radiance = vec3(Shade(origin, rotation * dvec3(ray)));
  const float w = weight * (use_gain != 0 ? G[index] : 1.0);
  I[index] += vec4(radiance.z * w, radiance.y * w, radiance.x * w, 0.0);
}
