//! Reading an OpenSim 4.x `.osim` document into plain data.
//!
//! Only what the elbow plant needs is read: gravity, bodies (mass, centre of mass,
//! inertia, wrap objects), joints (offset frames, coordinates, the CustomJoint
//! spatial transform), and the `Thelen2003Muscle`s (parameters, path points,
//! conditional path points, path wraps). Properties absent from the file take
//! OpenSim 4.6's defaults (documented on each field), exactly as OpenSim does when
//! it deserializes the same file. No number of the model is typed in this crate.

use crate::error::Error;
use crate::geom::Vec3;
use roxmltree::{Document, Node};

/// The arm26 model shipped with the crate (`reference/arm26.osim`, from the OpenSim
/// models distribution, CC BY 3.0, see `reference/README.md`), embedded at build
/// time so that an FMU carrying this crate is self-contained.
pub const ARM26_OSIM: &str = include_str!("../../reference/arm26.osim");

/// A reference to a physical frame: a body (or `ground`) plus a fixed offset.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameData {
    /// Body name (`"ground"` for the ground frame).
    pub body: String,
    /// Offset translation in the body frame (m).
    pub translation: Vec3,
    /// Offset orientation, body-fixed X-Y-Z Euler angles (rad).
    pub orientation: Vec3,
}

/// A generalized coordinate of a joint.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateData {
    /// Name, e.g. `r_elbow_flex`.
    pub name: String,
    /// `default_value` (rad).
    pub default_value: f64,
    /// `range` [min, max] (rad); OpenSim does not enforce it unless `clamped`.
    pub range: [f64; 2],
    /// `clamped` flag from the file.
    pub clamped: bool,
    /// `locked` flag from the file.
    pub locked: bool,
}

/// The function of one `TransformAxis` of a `CustomJoint`.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisFunction {
    /// `LinearFunction`: value = slope * q + intercept.
    Linear {
        /// Slope.
        slope: f64,
        /// Intercept.
        intercept: f64,
    },
    /// `Constant`: value independent of the coordinate.
    Constant(f64),
}

impl AxisFunction {
    /// Evaluates the function at coordinate value `q`.
    pub fn eval(&self, q: f64) -> f64 {
        match *self {
            AxisFunction::Linear { slope, intercept } => slope * q + intercept,
            AxisFunction::Constant(v) => v,
        }
    }
}

/// One of the six `TransformAxis` entries of a `CustomJoint` (three rotations, then
/// three translations).
#[derive(Debug, Clone, PartialEq)]
pub struct TransformAxisData {
    /// Coordinate driving this axis, if any.
    pub coordinate: Option<String>,
    /// Axis direction, in the parent offset frame (not necessarily unit in the file;
    /// OpenSim normalizes it).
    pub axis: Vec3,
    /// Function of the coordinate.
    pub function: AxisFunction,
}

/// Joint kind.
#[derive(Debug, Clone, PartialEq)]
pub enum JointKind {
    /// `WeldJoint`.
    Weld,
    /// `CustomJoint` with its six transform axes.
    Custom(Vec<TransformAxisData>),
}

/// A joint between a parent and a child frame.
#[derive(Debug, Clone, PartialEq)]
pub struct JointData {
    /// Joint name.
    pub name: String,
    /// Kind and spatial transform.
    pub kind: JointKind,
    /// Parent offset frame.
    pub parent: FrameData,
    /// Child offset frame.
    pub child: FrameData,
    /// Coordinates of the joint.
    pub coordinates: Vec<CoordinateData>,
}

/// Quadrant restriction of a wrap object (`quadrant` property).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quadrant {
    /// `all`: unconstrained.
    All,
    /// `+x`, `-y`, ...: wrap only on the side where `axis` has `sign`.
    Half {
        /// 0, 1, 2 for x, y, z.
        axis: usize,
        /// +1 or -1.
        sign: i32,
    },
}

/// The shape of a wrap object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WrapShape {
    /// `WrapCylinder` along its local z axis, centred at z = 0.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length (m) along z.
        length: f64,
    },
    /// `WrapEllipsoid` with semi-axes along its local x, y, z.
    Ellipsoid {
        /// Semi-axes (m).
        dimensions: Vec3,
    },
}

/// A wrap object fixed to a body.
#[derive(Debug, Clone, PartialEq)]
pub struct WrapObjectData {
    /// Name (referred to by `PathWrap::wrap_object`).
    pub name: String,
    /// Body carrying it.
    pub body: String,
    /// Shape and size.
    pub shape: WrapShape,
    /// `xyz_body_rotation` (rad).
    pub xyz_body_rotation: Vec3,
    /// `translation` in the body frame (m).
    pub translation: Vec3,
    /// `quadrant`.
    pub quadrant: Quadrant,
    /// `active`.
    pub active: bool,
}

/// A rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyData {
    /// Name.
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub mass_center: Vec3,
    /// Inertia about the centre of mass, `[Ixx Iyy Izz Ixy Ixz Iyz]` (kg m^2).
    pub inertia: [f64; 6],
}

/// A point of a muscle path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathPointData {
    /// Name.
    pub name: String,
    /// Body the point is fixed to.
    pub body: String,
    /// Location in the body frame (m).
    pub location: Vec3,
    /// For a `ConditionalPathPoint`: the coordinate and the closed range in which the
    /// point is part of the path.
    pub condition: Option<(String, [f64; 2])>,
}

/// Wrapping method of a `PathWrap`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapMethod {
    /// `hybrid` (the default).
    Hybrid,
    /// `midpoint`.
    Midpoint,
    /// `axial`.
    Axial,
}

/// A `PathWrap`: the muscle may wrap over `wrap_object` between path points
/// `range` (1-based, -1 = path end).
#[derive(Debug, Clone, PartialEq)]
pub struct PathWrapData {
    /// Name of the wrap object.
    pub wrap_object: String,
    /// Method (used by ellipsoids).
    pub method: WrapMethod,
    /// `range` (1-based first and last path point; values < 1 mean the path ends).
    pub range: [i32; 2],
}

/// `Thelen2003Muscle` properties. Those missing from the file take OpenSim 4.6's
/// constructor defaults (given in each field's doc), as OpenSim itself does.
#[derive(Debug, Clone, PartialEq)]
pub struct ThelenParams {
    /// `max_isometric_force` F_iso (N).
    pub max_isometric_force: f64,
    /// `optimal_fiber_length` l_o (m).
    pub optimal_fiber_length: f64,
    /// `tendon_slack_length` l_s (m).
    pub tendon_slack_length: f64,
    /// `pennation_angle_at_optimal` phi_o (rad).
    pub pennation_angle_at_optimal: f64,
    /// `max_contraction_velocity` v_max (optimal fibre lengths per second; default 10).
    pub max_contraction_velocity: f64,
    /// `FmaxTendonStrain` e0_T (default 0.04).
    pub fmax_tendon_strain: f64,
    /// `FmaxMuscleStrain` e0_M (default 0.6).
    pub fmax_muscle_strain: f64,
    /// `KshapeActive` gamma (default 0.45).
    pub kshape_active: f64,
    /// `KshapePassive` k_PE (default 5).
    pub kshape_passive: f64,
    /// `Af` (default 0.25).
    pub af: f64,
    /// `Flen` (default 1.4).
    pub flen: f64,
    /// `fv_linear_extrap_threshold` (default 0.95).
    pub fv_linear_extrap_threshold: f64,
    /// `maximum_pennation_angle` (default acos(0.1)).
    pub maximum_pennation_angle: f64,
    /// `activation_time_constant` tau_a (s; default 0.015).
    pub activation_time_constant: f64,
    /// `deactivation_time_constant` tau_d (s; default 0.05).
    pub deactivation_time_constant: f64,
    /// `minimum_activation` a_min (default 0.01).
    pub minimum_activation: f64,
}

/// A `Thelen2003Muscle` with its `GeometryPath`.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleData {
    /// Name.
    pub name: String,
    /// Parameters.
    pub params: ThelenParams,
    /// Path points in file order.
    pub points: Vec<PathPointData>,
    /// Path wraps in file order.
    pub wraps: Vec<PathWrapData>,
}

/// The parts of an `.osim` model this crate uses.
#[derive(Debug, Clone, PartialEq)]
pub struct OsimModel {
    /// Model name.
    pub name: String,
    /// Gravity in ground (m/s^2).
    pub gravity: Vec3,
    /// Bodies (ground excluded).
    pub bodies: Vec<BodyData>,
    /// Wrap objects of all bodies.
    pub wrap_objects: Vec<WrapObjectData>,
    /// Joints.
    pub joints: Vec<JointData>,
    /// Thelen 2003 muscles in file order.
    pub muscles: Vec<MuscleData>,
}

fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

fn text_of(n: Node, tag: &str, what: &str) -> Result<String, Error> {
    child(n, tag)
        .map(|c| c.text().unwrap_or("").trim().to_string())
        .ok_or_else(|| Error::Model(format!("{what}: missing <{tag}>")))
}

fn parse_floats(s: &str, what: &str) -> Result<Vec<f64>, Error> {
    s.split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| Error::Model(format!("{what}: `{t}` is not a number")))
        })
        .collect()
}

fn f64_of(n: Node, tag: &str, what: &str) -> Result<f64, Error> {
    let v = parse_floats(&text_of(n, tag, what)?, &format!("{what} <{tag}>"))?;
    if v.len() != 1 || !v[0].is_finite() {
        return Err(Error::Model(format!(
            "{what} <{tag}>: expected one finite number"
        )));
    }
    Ok(v[0])
}

fn f64_or(n: Node, tag: &str, what: &str, default: f64) -> Result<f64, Error> {
    if child(n, tag).is_some() {
        f64_of(n, tag, what)
    } else {
        Ok(default)
    }
}

fn vec_of(n: Node, tag: &str, what: &str, len: usize) -> Result<Vec<f64>, Error> {
    let v = parse_floats(&text_of(n, tag, what)?, &format!("{what} <{tag}>"))?;
    if v.len() != len || v.iter().any(|x| !x.is_finite()) {
        return Err(Error::Model(format!(
            "{what} <{tag}>: expected {len} finite numbers, found {}",
            v.len()
        )));
    }
    Ok(v)
}

fn vec3_of(n: Node, tag: &str, what: &str) -> Result<Vec3, Error> {
    let v = vec_of(n, tag, what, 3)?;
    Ok(Vec3::new(v[0], v[1], v[2]))
}

fn bool_or(n: Node, tag: &str, what: &str, default: bool) -> Result<bool, Error> {
    match child(n, tag) {
        None => Ok(default),
        Some(c) => match c.text().unwrap_or("").trim() {
            "true" => Ok(true),
            "false" => Ok(false),
            t => Err(Error::Model(format!(
                "{what} <{tag}>: `{t}` is not true/false"
            ))),
        },
    }
}

/// Last component of a socket path: `/bodyset/r_humerus` -> `r_humerus`,
/// `/ground` -> `ground`.
fn socket_target(s: &str) -> String {
    s.trim().rsplit('/').next().unwrap_or("").to_string()
}

fn objects<'a, 'i>(n: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    child(n, "objects")
        .into_iter()
        .flat_map(|o| o.children().filter(|c| c.is_element()))
}

fn name_of(n: Node) -> String {
    n.attribute("name").unwrap_or("").to_string()
}

fn parse_quadrant(s: &str, what: &str) -> Result<Quadrant, Error> {
    let q = match s {
        "-x" | "-X" => Quadrant::Half { axis: 0, sign: -1 },
        "x" | "+x" | "X" | "+X" => Quadrant::Half { axis: 0, sign: 1 },
        "-y" | "-Y" => Quadrant::Half { axis: 1, sign: -1 },
        "y" | "+y" | "Y" | "+Y" => Quadrant::Half { axis: 1, sign: 1 },
        "-z" | "-Z" => Quadrant::Half { axis: 2, sign: -1 },
        "z" | "+z" | "Z" | "+Z" => Quadrant::Half { axis: 2, sign: 1 },
        "all" | "ALL" | "All" | "Unassigned" | "" => Quadrant::All,
        other => return Err(Error::Model(format!("{what}: unknown quadrant `{other}`"))),
    };
    Ok(q)
}

fn parse_wrap_object(n: Node, body: &str) -> Result<WrapObjectData, Error> {
    let name = name_of(n);
    let what = format!("wrap object `{name}`");
    let shape = match n.tag_name().name() {
        "WrapCylinder" => WrapShape::Cylinder {
            radius: f64_of(n, "radius", &what)?,
            length: f64_of(n, "length", &what)?,
        },
        "WrapEllipsoid" => WrapShape::Ellipsoid {
            dimensions: vec3_of(n, "dimensions", &what)?,
        },
        other => {
            return Err(Error::Unsupported(format!(
                "{what}: wrap object type {other} (only WrapCylinder and WrapEllipsoid)"
            )))
        }
    };
    let quadrant = match child(n, "quadrant") {
        Some(q) => parse_quadrant(q.text().unwrap_or("").trim(), &what)?,
        None => Quadrant::All,
    };
    Ok(WrapObjectData {
        name,
        body: body.to_string(),
        shape,
        xyz_body_rotation: if child(n, "xyz_body_rotation").is_some() {
            vec3_of(n, "xyz_body_rotation", &what)?
        } else {
            Vec3::zeros()
        },
        translation: if child(n, "translation").is_some() {
            vec3_of(n, "translation", &what)?
        } else {
            Vec3::zeros()
        },
        quadrant,
        active: bool_or(n, "active", &what, true)?,
    })
}

fn parse_offset_frame(n: Node, what: &str) -> Result<(String, FrameData), Error> {
    let name = name_of(n);
    let body = socket_target(&text_of(n, "socket_parent", what)?);
    Ok((
        name,
        FrameData {
            body,
            translation: vec3_of(n, "translation", what)?,
            orientation: vec3_of(n, "orientation", what)?,
        },
    ))
}

fn parse_joint(n: Node) -> Result<JointData, Error> {
    let name = name_of(n);
    let what = format!("joint `{name}`");
    let mut frames = Vec::new();
    if let Some(fr) = child(n, "frames") {
        for f in fr.children().filter(|c| c.is_element()) {
            if f.tag_name().name() != "PhysicalOffsetFrame" {
                return Err(Error::Unsupported(format!(
                    "{what}: frame type {}",
                    f.tag_name().name()
                )));
            }
            frames.push(parse_offset_frame(f, &what)?);
        }
    }
    let resolve = |socket: &str| -> Result<FrameData, Error> {
        let target = socket_target(socket);
        if let Some((_, f)) = frames.iter().find(|(n, _)| *n == target) {
            Ok(f.clone())
        } else {
            // A socket naming a body (or ground) directly.
            Ok(FrameData {
                body: target,
                translation: Vec3::zeros(),
                orientation: Vec3::zeros(),
            })
        }
    };
    let parent = resolve(&text_of(n, "socket_parent_frame", &what)?)?;
    let childf = resolve(&text_of(n, "socket_child_frame", &what)?)?;
    let mut coordinates = Vec::new();
    if let Some(cs) = child(n, "coordinates") {
        for c in cs.children().filter(|c| c.is_element()) {
            let cname = name_of(c);
            let cw = format!("coordinate `{cname}`");
            let range = vec_of(c, "range", &cw, 2)?;
            coordinates.push(CoordinateData {
                default_value: f64_or(c, "default_value", &cw, 0.0)?,
                range: [range[0], range[1]],
                clamped: bool_or(c, "clamped", &cw, false)?,
                locked: bool_or(c, "locked", &cw, false)?,
                name: cname,
            });
        }
    }
    let kind = match n.tag_name().name() {
        "WeldJoint" => JointKind::Weld,
        "CustomJoint" => {
            let st = child(n, "SpatialTransform")
                .ok_or_else(|| Error::Model(format!("{what}: missing <SpatialTransform>")))?;
            let mut axes = Vec::new();
            for ta in st.children().filter(|c| c.is_element()) {
                let tw = format!("{what} TransformAxis `{}`", name_of(ta));
                let coord = child(ta, "coordinates")
                    .and_then(|c| c.text())
                    .map(|t| t.trim().to_string())
                    .filter(|t| !t.is_empty());
                if coord
                    .as_deref()
                    .is_some_and(|c| c.contains(char::is_whitespace))
                {
                    return Err(Error::Unsupported(format!("{tw}: several coordinates")));
                }
                let axis = vec3_of(ta, "axis", &tw)?;
                let function = if let Some(f) = child(ta, "LinearFunction") {
                    let c = vec_of(f, "coefficients", &tw, 2)?;
                    AxisFunction::Linear {
                        slope: c[0],
                        intercept: c[1],
                    }
                } else if let Some(f) = child(ta, "Constant") {
                    AxisFunction::Constant(f64_of(f, "value", &tw)?)
                } else {
                    return Err(Error::Unsupported(format!(
                        "{tw}: only LinearFunction and Constant functions"
                    )));
                };
                axes.push(TransformAxisData {
                    coordinate: coord,
                    axis,
                    function,
                });
            }
            if axes.len() != 6 {
                return Err(Error::Model(format!("{what}: expected 6 TransformAxis")));
            }
            JointKind::Custom(axes)
        }
        other => return Err(Error::Unsupported(format!("{what}: joint type {other}"))),
    };
    Ok(JointData {
        name,
        kind,
        parent,
        child: childf,
        coordinates,
    })
}

fn parse_muscle(n: Node) -> Result<MuscleData, Error> {
    let name = name_of(n);
    let what = format!("muscle `{name}`");
    let gp = child(n, "GeometryPath")
        .ok_or_else(|| Error::Model(format!("{what}: missing <GeometryPath>")))?;
    let pps = child(gp, "PathPointSet")
        .ok_or_else(|| Error::Model(format!("{what}: missing <PathPointSet>")))?;
    let mut points = Vec::new();
    for p in objects(pps) {
        let pname = name_of(p);
        let pw = format!("{what} point `{pname}`");
        let condition = match p.tag_name().name() {
            "PathPoint" => None,
            "ConditionalPathPoint" => {
                let coord = socket_target(&text_of(p, "socket_coordinate", &pw)?);
                let r = vec_of(p, "range", &pw, 2)?;
                Some((coord, [r[0], r[1]]))
            }
            other => {
                return Err(Error::Unsupported(format!(
                    "{pw}: path point type {other} (PathPoint and ConditionalPathPoint only)"
                )))
            }
        };
        points.push(PathPointData {
            body: socket_target(&text_of(p, "socket_parent_frame", &pw)?),
            location: vec3_of(p, "location", &pw)?,
            condition,
            name: pname,
        });
    }
    if points.len() < 2 {
        return Err(Error::Model(format!("{what}: fewer than two path points")));
    }
    let mut wraps = Vec::new();
    if let Some(pws) = child(gp, "PathWrapSet") {
        for w in objects(pws) {
            let ww = format!("{what} path wrap `{}`", name_of(w));
            let method = match child(w, "method").and_then(|m| m.text()).map(str::trim) {
                None | Some("hybrid") => WrapMethod::Hybrid,
                Some("midpoint") => WrapMethod::Midpoint,
                Some("axial") => WrapMethod::Axial,
                Some(o) => return Err(Error::Model(format!("{ww}: unknown method `{o}`"))),
            };
            let range = if child(w, "range").is_some() {
                let r = vec_of(w, "range", &ww, 2)?;
                [r[0] as i32, r[1] as i32]
            } else {
                [-1, -1]
            };
            wraps.push(PathWrapData {
                wrap_object: text_of(w, "wrap_object", &ww)?,
                method,
                range,
            });
        }
    }
    let params = ThelenParams {
        max_isometric_force: f64_of(n, "max_isometric_force", &what)?,
        optimal_fiber_length: f64_of(n, "optimal_fiber_length", &what)?,
        tendon_slack_length: f64_of(n, "tendon_slack_length", &what)?,
        pennation_angle_at_optimal: f64_or(n, "pennation_angle_at_optimal", &what, 0.0)?,
        max_contraction_velocity: f64_or(n, "max_contraction_velocity", &what, 10.0)?,
        fmax_tendon_strain: f64_or(n, "FmaxTendonStrain", &what, 0.04)?,
        fmax_muscle_strain: f64_or(n, "FmaxMuscleStrain", &what, 0.6)?,
        kshape_active: f64_or(n, "KshapeActive", &what, 0.45)?,
        kshape_passive: f64_or(n, "KshapePassive", &what, 5.0)?,
        af: f64_or(n, "Af", &what, 0.25)?,
        flen: f64_or(n, "Flen", &what, 1.4)?,
        fv_linear_extrap_threshold: f64_or(n, "fv_linear_extrap_threshold", &what, 0.95)?,
        maximum_pennation_angle: f64_or(n, "maximum_pennation_angle", &what, 0.1f64.acos())?,
        activation_time_constant: f64_or(n, "activation_time_constant", &what, 0.015)?,
        deactivation_time_constant: f64_or(n, "deactivation_time_constant", &what, 0.05)?,
        minimum_activation: f64_or(n, "minimum_activation", &what, 0.01)?,
    };
    Ok(MuscleData {
        name,
        params,
        points,
        wraps,
    })
}

impl OsimModel {
    /// Parses an `.osim` document (OpenSim 4.x format, `Version` >= 40000).
    pub fn parse(text: &str) -> Result<Self, Error> {
        let doc = Document::parse(text).map_err(|e| Error::Xml(e.to_string()))?;
        let root = doc.root_element();
        let model = if root.tag_name().name() == "Model" {
            root
        } else {
            child(root, "Model").ok_or_else(|| Error::Model("no <Model> element".into()))?
        };
        let g = vec3_of(model, "gravity", "model")?;
        let mut bodies = Vec::new();
        let mut wrap_objects = Vec::new();
        if let Some(bs) = child(model, "BodySet") {
            for b in objects(bs) {
                let bname = name_of(b);
                let what = format!("body `{bname}`");
                let inertia = vec_of(b, "inertia", &what, 6)?;
                if let Some(ws) = child(b, "WrapObjectSet") {
                    for w in objects(ws) {
                        wrap_objects.push(parse_wrap_object(w, &bname)?);
                    }
                }
                bodies.push(BodyData {
                    mass: f64_of(b, "mass", &what)?,
                    mass_center: vec3_of(b, "mass_center", &what)?,
                    inertia: [
                        inertia[0], inertia[1], inertia[2], inertia[3], inertia[4], inertia[5],
                    ],
                    name: bname,
                });
            }
        }
        let mut joints = Vec::new();
        if let Some(js) = child(model, "JointSet") {
            for j in objects(js) {
                joints.push(parse_joint(j)?);
            }
        }
        let mut muscles = Vec::new();
        if let Some(fs) = child(model, "ForceSet") {
            for f in objects(fs) {
                match f.tag_name().name() {
                    "Thelen2003Muscle" => muscles.push(parse_muscle(f)?),
                    other => {
                        return Err(Error::Unsupported(format!(
                            "force `{}` of type {other} (only Thelen2003Muscle)",
                            name_of(f)
                        )))
                    }
                }
            }
        }
        Ok(OsimModel {
            name: name_of(model),
            gravity: g,
            bodies,
            wrap_objects,
            joints,
            muscles,
        })
    }

    /// Reads and parses an `.osim` file from disk.
    pub fn from_path(path: impl AsRef<std::path::Path>) -> Result<Self, Error> {
        let p = path.as_ref();
        let text = std::fs::read_to_string(p)
            .map_err(|e| Error::Io(format!("reading {}: {e}", p.display())))?;
        Self::parse(&text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_embedded_arm26() {
        let m = OsimModel::parse(ARM26_OSIM).unwrap();
        assert_eq!(m.name, "arm26");
        let names: Vec<_> = m.muscles.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, crate::MUSCLES);
        assert_eq!(m.gravity, Vec3::new(0.0, -9.8066, 0.0));
        let fore = m
            .bodies
            .iter()
            .find(|b| b.name == "r_ulna_radius_hand")
            .unwrap();
        assert_eq!(fore.mass, 1.534315);
        assert_eq!(m.wrap_objects.len(), 4);
        let bic = &m.muscles[3];
        assert_eq!(bic.points.len(), 9);
        assert_eq!(bic.wraps[0].range, [2, 3]);
        // Absent from the file: OpenSim's default.
        assert_eq!(bic.params.minimum_activation, 0.01);
        assert_eq!(bic.params.fmax_tendon_strain, 0.033);
    }

    #[test]
    fn bad_input_is_named() {
        let e = OsimModel::parse("<OpenSimDocument><Model name=\"x\"></Model></OpenSimDocument>")
            .unwrap_err();
        assert!(e.to_string().contains("gravity"), "{e}");
        assert!(matches!(OsimModel::parse("<a"), Err(Error::Xml(_))));
        let bad = ARM26_OSIM.replace("<radius>0.016</radius>", "<radius>abc</radius>");
        let e = OsimModel::parse(&bad).unwrap_err();
        assert!(e.to_string().contains("TRI"), "{e}");
    }
}
