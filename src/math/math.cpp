// Out-of-line parts of the math module: matrix products, inverse and the standard transforms.
// The projection matrices follow the OpenGL conventions (glFrustum/glOrtho, clip z in [-w, w])
// so that clip-space numbers match a fixed-function pipeline.
#include "shade/math.h"

namespace shade {

Mat4 operator*(const Mat4& a, const Mat4& b) {
    Mat4 r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            float s = 0;
            for (int k = 0; k < 4; ++k) s += a.m[i][k] * b.m[k][j];
            r.m[i][j] = s;
        }
    return r;
}

Mat4 transpose(const Mat4& a) {
    Mat4 r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) r.m[i][j] = a.m[j][i];
    return r;
}

namespace {
// Cofactor expansion in double precision: the matrices are small and inverses feed normals.
struct Cofactors {
    double c[4][4];
    double det;
};
Cofactors cofactors(const Mat4& a) {
    Cofactors r{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            double sub[3][3];
            for (int ii = 0, si = 0; ii < 4; ++ii) {
                if (ii == i) continue;
                for (int jj = 0, sj = 0; jj < 4; ++jj) {
                    if (jj == j) continue;
                    sub[si][sj++] = a.m[ii][jj];
                }
                ++si;
            }
            const double minor = sub[0][0] * (sub[1][1] * sub[2][2] - sub[1][2] * sub[2][1]) -
                                 sub[0][1] * (sub[1][0] * sub[2][2] - sub[1][2] * sub[2][0]) +
                                 sub[0][2] * (sub[1][0] * sub[2][1] - sub[1][1] * sub[2][0]);
            r.c[i][j] = ((i + j) % 2 ? -1.0 : 1.0) * minor;
        }
    for (int j = 0; j < 4; ++j) r.det += a.m[0][j] * r.c[0][j];
    return r;
}
} // namespace

float determinant(const Mat4& a) { return static_cast<float>(cofactors(a).det); }

Mat4 inverse(const Mat4& a) {
    const Cofactors c = cofactors(a);
    Mat4 r;
    if (c.det == 0) {
        for (auto& row : r.m) row.fill(0);
        return r;
    }
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) r.m[i][j] = static_cast<float>(c.c[j][i] / c.det);
    return r;
}

Mat4 translate(Vec3 t) {
    Mat4 r;
    r.m[0][3] = t.x;
    r.m[1][3] = t.y;
    r.m[2][3] = t.z;
    return r;
}

Mat4 scale(Vec3 s) {
    Mat4 r;
    r.m[0][0] = s.x;
    r.m[1][1] = s.y;
    r.m[2][2] = s.z;
    return r;
}

Mat4 rotate(float angle, Vec3 axis) {
    // Rodrigues' rotation formula in matrix form (as glRotate).
    const Vec3 a = normalize(axis);
    const float c = std::cos(angle), s = std::sin(angle), t = 1 - c;
    Mat4 r;
    r.m[0] = {t * a.x * a.x + c, t * a.x * a.y - s * a.z, t * a.x * a.z + s * a.y, 0};
    r.m[1] = {t * a.x * a.y + s * a.z, t * a.y * a.y + c, t * a.y * a.z - s * a.x, 0};
    r.m[2] = {t * a.x * a.z - s * a.y, t * a.y * a.z + s * a.x, t * a.z * a.z + c, 0};
    return r;
}

Mat4 world_from_camera(Vec3 eye, Vec3 target, Vec3 up) {
    const Vec3 back = normalize(eye - target); // camera +z
    const Vec3 right = normalize(cross(up, back));
    const Vec3 true_up = cross(back, right);
    Mat4 r;
    for (int i = 0; i < 3; ++i) {
        r.m[i][0] = right[i];
        r.m[i][1] = true_up[i];
        r.m[i][2] = back[i];
        r.m[i][3] = eye[i];
    }
    return r;
}

Mat4 perspective(float fov_y, float aspect, float near, float far) {
    const float f = 1.0f / std::tan(fov_y / 2);
    Mat4 r;
    r.m[0] = {f / aspect, 0, 0, 0};
    r.m[1] = {0, f, 0, 0};
    r.m[2] = {0, 0, (far + near) / (near - far), 2 * far * near / (near - far)};
    r.m[3] = {0, 0, -1, 0};
    return r;
}

Mat4 orthographic(float height, float aspect, float near, float far) {
    Mat4 r;
    r.m[0][0] = 2 / (height * aspect);
    r.m[1][1] = 2 / height;
    r.m[2][2] = -2 / (far - near);
    r.m[2][3] = -(far + near) / (far - near);
    return r;
}

} // namespace shade
