// Phong shading (Phong 1975, "Illumination for computer generated pictures") with a material.
in vec3 world_position;
in vec3 world_normal;
out vec4 frag_colour;

uniform vec3 camera_position;
uniform vec3 light_direction;  // towards the light, world space, unit
uniform vec3 material_colour;
uniform float material_ambient;
uniform float material_specular;
uniform float material_shininess;
uniform bool wireframe;

void main() {
  if (wireframe) {
    frag_colour = vec4(0.9, 0.95, 1.0, 1.0);
    return;
  }
  vec3 n = normalize(world_normal);
  vec3 v = normalize(camera_position - world_position);
  if (dot(n, v) < 0.0) n = -n;
  vec3 l = normalize(light_direction);
  float diffuse = max(dot(n, l), 0.0);
  vec3 r = reflect(-l, n);
  float specular = diffuse > 0.0 ? pow(max(dot(r, v), 0.0), material_shininess) : 0.0;
  vec3 colour = material_colour * (material_ambient + (1.0 - material_ambient) * diffuse) +
                vec3(material_specular * specular);
  frag_colour = vec4(colour, 1.0);
}
