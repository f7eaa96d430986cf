// Screen-space fluid, shading: the eye-space surface point from the smoothed depth, its normal
// from the depth's differences (the smaller one on each axis, so silhouettes do not bend it),
// Phong with the metaball pipeline's light and material, Beer-Lambert absorption of what lies
// behind by the thickness, tinted by the material's colour (dual-source blended).
uniform sampler2D depth_in;
uniform sampler2D thickness_in;
uniform mat4 projection;
uniform mat4 inverse_view;
uniform vec3 light_direction;  // world, unit, towards the light
uniform vec3 material_colour;
uniform float material_ambient;
uniform float material_specular;
uniform float material_shininess;
uniform float absorption;  // per metre of fluid
uniform float reflectivity;  // Schlick's R0; 0: no reflection
uniform bool output_normals;  // write the eye-space normal instead (tests)
// Dual-source blending: the renderer blends dst = frag_colour + dst * frag_transmittance.
layout(location = 0, index = 0) out vec4 frag_colour;
layout(location = 0, index = 1) out vec4 frag_transmittance;

// The environment a reflective fluid mirrors: a sky gradient over a dim ground (world y up).
vec3 sky_colour(vec3 d) {
  float up = clamp(d.y, -1.0, 1.0);
  vec3 ground = vec3(0.22, 0.21, 0.20);
  vec3 horizon = vec3(0.78, 0.84, 0.92);
  vec3 zenith = vec3(0.30, 0.50, 0.85);
  return up < 0.0 ? mix(horizon, ground, min(1.0, -up * 4.0)) : mix(horizon, zenith, sqrt(up));
}

// The eye-space point at eye depth z on a pixel's ray: the ray's direction is affine in the
// pixel (inverse_projection applied to the pixel's NDC, before the division by w, which cancels),
// so it is ray_origin + pixel centre . (ray_dx, ray_dy), with no matrix or normalisation per pixel.
uniform vec3 ray_origin;
uniform vec3 ray_dx;
uniform vec3 ray_dy;
vec3 eye_point(ivec2 pixel, float z) {
  vec3 dir = ray_origin + (float(pixel.x) + 0.5) * ray_dx + (float(pixel.y) + 0.5) * ray_dy;
  return dir * (z / -dir.z);
}

// A neighbour's smoothed depth, 0 where it has no fluid or lies off the image.
float neighbour_depth(ivec2 at, ivec2 size) {
  bool inside = all(greaterThanEqual(at, ivec2(0))) && all(lessThan(at, size));
  float z = inside ? texelFetch(depth_in, at, 0).r : 0.0;
  return is_fluid(z) ? z : 0.0;
}

void main() {
  ivec2 here = ivec2(gl_FragCoord.xy);
  float z = texelFetch(depth_in, here, 0).r;
  if (!is_fluid(z)) discard;
  ivec2 size = textureSize(depth_in, 0);
  vec3 p = eye_point(here, z);
  // The four neighbours, written out (arrays indexed in a loop cost llvmpipe a gather each).
  float z_right = neighbour_depth(here + ivec2(1, 0), size);
  float z_left = neighbour_depth(here + ivec2(-1, 0), size);
  float z_up = neighbour_depth(here + ivec2(0, 1), size);
  float z_down = neighbour_depth(here + ivec2(0, -1), size);
  vec3 right = z_right > 0.0 ? eye_point(here + ivec2(1, 0), z_right) - p : vec3(0.0);
  vec3 left = z_left > 0.0 ? eye_point(here + ivec2(-1, 0), z_left) - p : vec3(0.0);
  vec3 up = z_up > 0.0 ? eye_point(here + ivec2(0, 1), z_up) - p : vec3(0.0);
  vec3 down = z_down > 0.0 ? eye_point(here + ivec2(0, -1), z_down) - p : vec3(0.0);
  // Per axis the neighbour on the same surface: the one with fluid and the smaller jump.
  vec3 dx = (z_right > 0.0 && (z_left <= 0.0 || abs(right.z) <= abs(left.z))) ? right : -left;
  vec3 dy = (z_up > 0.0 && (z_down <= 0.0 || abs(up.z) <= abs(down.z))) ? up : -down;
  vec3 n = cross(dx, dy);
  n = dot(n, n) > 0.0 ? normalize(n) : vec3(0.0, 0.0, 1.0);
  if (n.z < 0.0) n = -n;  // towards the eye
  if (output_normals) {
    frag_colour = vec4(n, 1.0);
    frag_transmittance = vec4(0.0);
  } else {
    vec3 world_n = normalize(mat3(inverse_view) * n);
    vec3 world_v = normalize(mat3(inverse_view) * -normalize(p));
    vec3 l = normalize(light_direction);
    float diffuse = max(dot(world_n, l), 0.0);
    vec3 r = reflect(-l, world_n);
    float specular = diffuse > 0.0 ? pow(max(dot(r, world_v), 0.0), material_shininess) : 0.0;
    vec3 lit = material_colour * (material_ambient + (1.0 - material_ambient) * diffuse);
    float thickness = texelFetch(thickness_in, here, 0).r;
    float opacity = 1.0 - exp(-absorption * thickness);
    if (reflectivity > 0.0) {
      // Schlick's Fresnel; the reflected sky is seen whatever lies behind (it is in front).
      float fresnel = reflectivity + (1.0 - reflectivity) * pow(1.0 - max(dot(world_n, world_v), 0.0), 5.0);
      lit = mix(lit, sky_colour(reflect(-world_v, world_n)), fresnel);
      opacity = max(opacity, fresnel);
    }
    // The fluid's own light weighted by its opacity, plus the highlight; what lies behind (the
    // background, or an obstacle) comes through the rest, tinted by Beer-Lambert absorption of
    // the channels the material's colour lacks: exp(-absorption thickness (1 - colour)).
    vec3 tint = exp(-absorption * thickness * (vec3(1.0) - material_colour));
    frag_colour = vec4(lit * opacity + vec3(material_specular * specular), opacity);
    frag_transmittance = vec4((1.0 - opacity) * tint, 1.0 - opacity);
  }
  vec4 clip = projection * vec4(p, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
}
