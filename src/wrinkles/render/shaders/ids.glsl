// Triangle ids: which triangle is visible at each pixel (an ID buffer), for picking landmarks.
// Positions come already skinned (the rest pose, on the CPU); the target is one float channel
// holding the global triangle index + 1 (0: nothing there).
#if defined VERTEX_SHADER

in vec3 in_position;
uniform mat4 u_view_proj;

void main() {
    gl_Position = u_view_proj * vec4(in_position, 1.0);
}

#elif defined FRAGMENT_SHADER

uniform int u_first;  // the global index of this primitive's first triangle
out float f_id;

void main() {
    f_id = float(u_first + gl_PrimitiveID + 1);
}

#endif
