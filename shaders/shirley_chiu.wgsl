// shirley_chiu.wgsl: the Shirley-Chiu maps between the unit disk and the
// unit square, the tensor-tree coordinates (Radiance's SDdisk2square and
// SDsquare2disk), shared by the BSDF evaluation kernel (bsdf_eval.wgsl)
// and the tracer's packed BSDFs (bsdf_packed.wgsl).
// WGSL has no includes: the loader (daylight_shaders::load) puts it before
// the files whose `// requires:` header names it, so its names carry the SC_ prefix to stay clear of theirs.
//
// CPU twin of disk_to_square: daylight_bsdf::flat::disk_to_square_f,
// statement for statement (the evaluation test compares the two bit for
// bit).

const SC_PI: f32 = 3.14159265358979;
const SC_FRAC_PI_4: f32 = 0.785398163397448;

// Unit disk point (x, y) to the unit square.
fn disk_to_square(x: f32, y: f32) -> vec2<f32> {
    let r = sqrt(x * x + y * y);
    var phi = atan2(y, x);
    if (phi < -SC_FRAC_PI_4) {
        phi = phi + 2.0 * SC_PI;
    }
    var a: f32;
    var b: f32;
    if (phi < SC_FRAC_PI_4) {
        a = r;
        b = phi * a / SC_FRAC_PI_4;
    } else if (phi < 3.0 * SC_FRAC_PI_4) {
        b = r;
        a = -(phi - SC_PI / 2.0) * b / SC_FRAC_PI_4;
    } else if (phi < 5.0 * SC_FRAC_PI_4) {
        a = -r;
        b = (phi - SC_PI) * a / SC_FRAC_PI_4;
    } else {
        b = -r;
        a = -(phi - 3.0 * SC_PI / 2.0) * b / SC_FRAC_PI_4;
    }
    return vec2<f32>((a + 1.0) * 0.5, (b + 1.0) * 0.5);
}

// Unit square point to the unit disk, the inverse (Radiance's
// SDsquare2disk; CPU: daylight_bsdf::tree::square_to_disk).
fn square_to_disk(sx: f32, sy: f32) -> vec2<f32> {
    let a = 2.0 * sx - 1.0;
    let b = 2.0 * sy - 1.0;
    var r: f32;
    var phi: f32;
    if (a > -b) {
        if (a > b) {
            r = a;
            phi = SC_FRAC_PI_4 * (b / a);
        } else {
            r = b;
            phi = SC_FRAC_PI_4 * (2.0 - a / b);
        }
    } else if (a < b) {
        r = -a;
        phi = SC_FRAC_PI_4 * (4.0 + b / a);
    } else {
        r = -b;
        phi = 0.0;
        if (b != 0.0) {
            phi = SC_FRAC_PI_4 * (6.0 - a / b);
        }
    }
    // Past pi the driver's sin and cos lose accuracy: the same angle less
    // a turn.
    if (phi > SC_PI) {
        phi = phi - 2.0 * SC_PI;
    }
    return vec2<f32>(r * cos(phi), r * sin(phi));
}
