flat in uvec4 v_data;
void main() {
  vec3 o, d
  o = vec3(0.0);
}
