//! Loading a [`Chain`] from a URDF file, as ROS robots publish them.
//!
//! The XML is read by `urdf-rs`; this module checks the tree, picks the
//! chain from the root to the flange, folds fixed joints into bodies,
//! converts metres to [mm], resolves `package://` paths (the cell's
//! `package_paths`, then `ROS_PACKAGE_PATH`) and loads collision geometry.
//! Visual geometry that cannot be read is skipped with one note.

use std::collections::HashMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra as na;
use thiserror::Error;

use super::chain::{Body, Chain, ChainError, Geometry, Inertial, Joint, JointKind, JointLimits};
use super::chain::{Link, Shape};
use super::mesh::{MeshError, TriMesh};
use crate::math::{Iso3, Mat3, Real, Rot3, Vec3};

/// Metres to millimetres.
const MM_PER_M: Real = 1000.0;

/// The largest joint effort read [N·mm or N] (the cell's `EFFORT_RANGE`
/// ceiling): beyond it a torque check means nothing.
const MAX_EFFORT: Real = 1e15;

/// Where to look for files and which link carries the tool.
#[derive(Clone, Debug, Default)]
pub struct UrdfOptions {
    /// Directories searched first for `package://NAME/...`.
    pub package_paths: Vec<PathBuf>,
    /// The value of `ROS_PACKAGE_PATH` (`:`-separated), searched after.
    pub ros_package_path: Option<OsString>,
    /// The flange link; by default the end of the longest chain.
    pub flange: Option<String>,
    /// Whether collision and visual geometry are read at all.
    pub geometry: GeometryLoading,
}

/// Which geometry the loader reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GeometryLoading {
    /// Collision geometry (must load) and visual geometry (skipped with a
    /// note where unreadable).
    #[default]
    All,
    /// None: kinematics and dynamics only (e.g. a URDF shipped without its
    /// meshes).
    None,
}

impl UrdfOptions {
    /// Options with `ROS_PACKAGE_PATH` taken from the environment.
    pub fn with_ros_package_path_from_env(mut self) -> UrdfOptions {
        self.ros_package_path = std::env::var_os("ROS_PACKAGE_PATH");
        self
    }
}

/// A chain and what the loader has to say about it.
#[derive(Clone, Debug)]
pub struct LoadedChain {
    pub chain: Chain,
    /// Remarks that are not errors (skipped visual meshes, frozen joints).
    pub notes: Vec<String>,
}

/// Why a URDF could not be loaded. Every variant names the file.
#[derive(Debug, Error)]
pub enum UrdfError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}: malformed URDF in {element}: {message}")]
    MalformedElement {
        file: PathBuf,
        element: String,
        line: usize,
        message: String,
    },
    #[error("{file}: malformed URDF: {message}")]
    Malformed { file: PathBuf, message: String },
    #[error("{}: {element}: {message}", at(.file, *.line))]
    Invalid {
        file: PathBuf,
        element: String,
        /// 1-based line of the element (or of its part the message names).
        line: Option<u32>,
        message: String,
    },
    #[error("{file}: no link named `{link}` ({what}); the links are `{}`", .links.join("`, `"))]
    NoSuchLink {
        file: PathBuf,
        link: String,
        what: String,
        /// Every link of the URDF, in file order.
        links: Vec<String>,
    },
    #[error(
        "{file}: the longest chain ends at `{end}`, a gripper finger (its joint and `{sibling}` branch off `{branch}`); give the flange in the cell (`flange = \"…\"`), e.g. one of `{}`",
        .candidates.join("`, `")
    )]
    FingerFlange {
        file: PathBuf,
        end: String,
        branch: String,
        sibling: String,
        /// The links of the chain from the branch point back to the root.
        candidates: Vec<String>,
    },
    #[error("{}: link `{link}` {message}: {source}", at(.file, *.line))]
    CollisionMesh {
        file: PathBuf,
        link: String,
        /// 1-based line of the `<mesh filename>`.
        line: Option<u32>,
        message: String,
        #[source]
        source: Box<MeshError>,
    },
    #[error(
        "{}: link `{link}`: package `{package}` of `{uri}` not found (searched {})",
        at(.file, *.line), searched_text(.searched)
    )]
    PackageNotFound {
        file: PathBuf,
        link: String,
        /// 1-based line of the `<mesh filename>`.
        line: Option<u32>,
        uri: String,
        package: String,
        searched: Box<[PathBuf]>,
    },
    #[error("{file}: {source}")]
    Chain {
        file: PathBuf,
        #[source]
        source: ChainError,
    },
}

/// `FILE:LINE` or `FILE`.
fn at(file: &Path, line: Option<u32>) -> String {
    match line {
        Some(l) => format!("{}:{l}", file.display()),
        None => file.display().to_string(),
    }
}

fn searched_text(searched: &[PathBuf]) -> String {
    if searched.is_empty() {
        return "nowhere: give the cell `package_paths` or set ROS_PACKAGE_PATH".into();
    }
    let list: Vec<String> = searched.iter().map(|p| p.display().to_string()).collect();
    list.join(", ")
}

impl UrdfError {
    /// The URDF file the error is about.
    pub fn file(&self) -> &Path {
        match self {
            UrdfError::Io { file, .. }
            | UrdfError::MalformedElement { file, .. }
            | UrdfError::Malformed { file, .. }
            | UrdfError::Invalid { file, .. }
            | UrdfError::NoSuchLink { file, .. }
            | UrdfError::FingerFlange { file, .. }
            | UrdfError::CollisionMesh { file, .. }
            | UrdfError::PackageNotFound { file, .. }
            | UrdfError::Chain { file, .. } => file,
        }
    }

    /// The file and 1-based line at fault, when the error has one.
    pub fn place(&self) -> Option<(&Path, usize)> {
        match self {
            UrdfError::MalformedElement { file, line, .. } => Some((file, *line)),
            UrdfError::Invalid { file, line, .. }
            | UrdfError::CollisionMesh { file, line, .. }
            | UrdfError::PackageNotFound { file, line, .. } => {
                line.map(|l| (file.as_path(), l as usize))
            }
            _ => None,
        }
    }
}

/// Load the URDF file at `path`.
pub fn load_urdf(path: &Path, options: &UrdfOptions) -> Result<LoadedChain, UrdfError> {
    let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_urdf(&text, path, options)
}

/// Load URDF `text` as if read from `file` (relative mesh paths start from
/// its folder).
pub fn parse_urdf(
    text: &str,
    file: &Path,
    options: &UrdfOptions,
) -> Result<LoadedChain, UrdfError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| locate_malformed(text, file, e))?;
    Builder {
        file,
        text,
        dir: file.parent().unwrap_or(Path::new(".")),
        options,
        notes: Vec::new(),
        skipped_visuals: Vec::new(),
    }
    .build(&robot)
}

struct Builder<'a> {
    file: &'a Path,
    /// The URDF text, to find the line of an element at fault.
    text: &'a str,
    dir: &'a Path,
    options: &'a UrdfOptions,
    notes: Vec<String>,
    skipped_visuals: Vec<String>,
}

fn pose_to_iso(p: &urdf_rs::Pose) -> Iso3 {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Iso3::from_parts(
        na::Translation3::new(x * MM_PER_M, y * MM_PER_M, z * MM_PER_M),
        Rot3::from_euler_angles(r, pi, ya),
    )
}

impl Builder<'_> {
    fn invalid(&self, element: String, message: impl Into<String>) -> UrdfError {
        let message = message.into();
        UrdfError::Invalid {
            file: self.file.to_path_buf(),
            line: element_line(self.text, &element, &message).map(|l| l as u32),
            element,
            message,
        }
    }

    /// The line of the `<mesh filename="uri">` of `link`.
    fn mesh_line(&self, link: &str, uri: &str) -> Option<u32> {
        let (start, end) = find_element(self.text, "link", link)?;
        let at = start + self.text[start..end].find(uri)?;
        Some(line_of(self.text, at) as u32)
    }

    fn build(mut self, robot: &urdf_rs::Robot) -> Result<LoadedChain, UrdfError> {
        let mut link_index: HashMap<&str, usize> = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(
                    self.invalid(format!("<link name=\"{}\">", l.name), "duplicate link name")
                );
            }
        }
        if robot.links.is_empty() {
            return Err(self.invalid("<robot>".into(), "no <link>"));
        }
        // parent_joint[link] = index of the joint whose child it is.
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        let mut joint_names = HashMap::new();
        for (ji, j) in robot.joints.iter().enumerate() {
            let element = format!("<joint name=\"{}\">", j.name);
            if joint_names.insert(j.name.as_str(), ji).is_some() {
                return Err(self.invalid(element, "duplicate joint name"));
            }
            let parent = *link_index.get(j.parent.link.as_str()).ok_or_else(|| {
                self.invalid(
                    element.clone(),
                    format!("parent link `{}` does not exist", j.parent.link),
                )
            })?;
            let child = *link_index.get(j.child.link.as_str()).ok_or_else(|| {
                self.invalid(
                    element.clone(),
                    format!("child link `{}` does not exist", j.child.link),
                )
            })?;
            if let Some(other) = parent_joint[child] {
                return Err(self.invalid(
                    element,
                    format!(
                        "link `{}` is already the child of joint `{}`",
                        j.child.link, robot.joints[other].name
                    ),
                ));
            }
            parent_joint[child] = Some(ji);
            children[parent].push(ji);
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(self.invalid("<robot>".into(), "the joints form a cycle: no root link"))
            }
            many => {
                let names: Vec<&str> = many.iter().map(|&l| robot.links[l].name.as_str()).collect();
                return Err(self.invalid(
                    "<robot>".into(),
                    format!("several root links (not children of any joint): {names:?}"),
                ));
            }
        };
        // Depth in moving joints from the root; also catches cycles cut off from the root.
        let mut depth: Vec<Option<(usize, usize)>> = vec![None; robot.links.len()];
        depth[root] = Some((0, 0));
        let mut order = vec![root];
        let mut k = 0;
        while k < order.len() {
            let l = order[k];
            k += 1;
            let (moving, total) = depth[l].unwrap_or((0, 0));
            for &ji in &children[l] {
                let j = &robot.joints[ji];
                let c = link_index[j.child.link.as_str()];
                let step = usize::from(is_moving(&j.joint_type));
                depth[c] = Some((moving + step, total + 1));
                order.push(c);
            }
        }
        if let Some(l) = (0..robot.links.len()).find(|&l| depth[l].is_none()) {
            return Err(self.invalid(
                format!("<link name=\"{}\">", robot.links[l].name),
                "not connected to the root (the joints form a cycle)",
            ));
        }
        let flange = match &self.options.flange {
            Some(name) => *link_index
                .get(name.as_str())
                .ok_or_else(|| UrdfError::NoSuchLink {
                    file: self.file.to_path_buf(),
                    link: name.clone(),
                    what: "the flange".into(),
                    links: robot.links.iter().map(|l| l.name.clone()).collect(),
                })?,
            None => {
                // The end of the longest chain: most moving joints, then most
                // joints, then first in the file.
                let mut best = root;
                for l in 0..robot.links.len() {
                    if children[l].is_empty() && depth[l] > depth[best] {
                        best = l;
                    }
                }
                self.refuse_finger(robot, best, &parent_joint, &children, &link_index)?;
                let moving = depth[best].map_or(0, |d| d.0);
                self.notes.push(format!(
                    "{}: no flange given: the chain ends at link `{}` ({moving} moving joints); \
                     give `flange = \"…\"` in the cell to choose another",
                    self.file.display(),
                    robot.links[best].name
                ));
                best
            }
        };
        // Path root → flange as joint indices.
        let mut path = Vec::new();
        let mut l = flange;
        while let Some(ji) = parent_joint[l] {
            path.push(ji);
            l = link_index[robot.joints[ji].parent.link.as_str()];
        }
        path.reverse();
        let on_path: Vec<bool> = {
            let mut v = vec![false; robot.joints.len()];
            for &ji in &path {
                v[ji] = true;
            }
            v
        };

        let mut joints = Vec::new();
        let mut bodies = vec![Body::default()];
        // Frame of the current link in the current body.
        let mut link_in_body = Iso3::identity();
        let mut current_link = root;
        self.attach(
            robot,
            &link_index,
            &children,
            &on_path,
            current_link,
            0,
            link_in_body,
            &mut bodies,
        )?;
        for &ji in &path {
            let j = &robot.joints[ji];
            let origin = pose_to_iso(&j.origin);
            let child = link_index[j.child.link.as_str()];
            if is_moving(&j.joint_type) {
                joints.push(self.joint(j, link_in_body * origin)?);
                bodies.push(Body::default());
                link_in_body = Iso3::identity();
            } else {
                self.check_supported(j)?;
                link_in_body *= origin;
            }
            current_link = child;
            let b = bodies.len() - 1;
            self.attach(
                robot,
                &link_index,
                &children,
                &on_path,
                current_link,
                b,
                link_in_body,
                &mut bodies,
            )?;
        }
        if !self.skipped_visuals.is_empty() {
            let first = &self.skipped_visuals[0];
            self.notes.push(format!(
                "{}: visual geometry skipped: {} mesh(es) not readable (first: {first})",
                self.file.display(),
                self.skipped_visuals.len()
            ));
        }
        let chain = Chain::new(
            robot.name.clone(),
            joints,
            bodies,
            robot.links[flange].name.clone(),
            link_in_body,
        )
        .map_err(|source| UrdfError::Chain {
            file: self.file.to_path_buf(),
            source,
        })?;
        Ok(LoadedChain {
            chain,
            notes: self.notes,
        })
    }

    /// A default chain that ends on a gripper finger (its last moving joint
    /// branches off a link beside another moving joint, as Panda's two
    /// fingers do) is refused: the flange is the hand, which the cell must
    /// name.
    fn refuse_finger(
        &self,
        robot: &urdf_rs::Robot,
        end: usize,
        parent_joint: &[Option<usize>],
        children: &[Vec<usize>],
        link_index: &HashMap<&str, usize>,
    ) -> Result<(), UrdfError> {
        // the last two moving joints of the path to `end` (a finger's tip
        // may have a joint of its own, as the Kinova's have)
        let mut l = end;
        let mut found = None;
        let mut seen = 0;
        while let Some(ji) = parent_joint[l] {
            let parent = link_index[robot.joints[ji].parent.link.as_str()];
            if is_moving(&robot.joints[ji].joint_type) {
                if let Some(s) = moving_beside(robot, parent, ji, children, link_index) {
                    found = Some((parent, s));
                    break;
                }
                seen += 1;
                if seen == 2 {
                    break;
                }
            }
            l = parent;
        }
        let Some((branch, sibling)) = found else {
            return Ok(());
        };
        let mut candidates = Vec::new();
        let mut l = branch;
        loop {
            candidates.push(robot.links[l].name.clone());
            match parent_joint[l] {
                Some(ji) if candidates.len() < 4 => {
                    l = link_index[robot.joints[ji].parent.link.as_str()];
                }
                _ => break,
            }
        }
        Err(UrdfError::FingerFlange {
            file: self.file.to_path_buf(),
            end: robot.links[end].name.clone(),
            branch: robot.links[branch].name.clone(),
            sibling,
            candidates,
        })
    }

    fn check_supported(&self, j: &urdf_rs::Joint) -> Result<(), UrdfError> {
        match j.joint_type {
            urdf_rs::JointType::Floating
            | urdf_rs::JointType::Planar
            | urdf_rs::JointType::Spherical => Err(self.invalid(
                format!("<joint name=\"{}\">", j.name),
                format!(
                    "joint type {:?} is not supported in a robot chain",
                    j.joint_type
                ),
            )),
            _ => Ok(()),
        }
    }

    fn joint(&self, j: &urdf_rs::Joint, origin: Iso3) -> Result<Joint, UrdfError> {
        let element = format!("<joint name=\"{}\">", j.name);
        if j.mimic.is_some() {
            return Err(self.invalid(element, "a <mimic> joint cannot be part of the robot chain"));
        }
        let axis = Vec3::from(j.axis.xyz.0);
        let axis = na::Unit::try_new(axis, 1e-12)
            .ok_or_else(|| self.invalid(element.clone(), "<axis xyz> is zero"))?;
        let lim = &j.limit;
        for (what, v) in [
            ("lower", lim.lower),
            ("upper", lim.upper),
            ("effort", lim.effort),
            ("velocity", lim.velocity),
        ] {
            if !v.is_finite() {
                return Err(self.invalid(
                    element.clone(),
                    format!("<limit {what}> is not a finite number"),
                ));
            }
        }
        if lim.velocity < 0.0 || lim.effort < 0.0 {
            return Err(self.invalid(element, "<limit> velocity and effort must not be negative"));
        }
        let (kind, scale) = match j.joint_type {
            urdf_rs::JointType::Revolute => (JointKind::Revolute, 1.0),
            urdf_rs::JointType::Continuous => (JointKind::Continuous, 1.0),
            urdf_rs::JointType::Prismatic => (JointKind::Prismatic, MM_PER_M),
            _ => {
                return Err(self.invalid(
                    element,
                    format!("joint type {:?} is not a moving joint", j.joint_type),
                ))
            }
        };
        let (min, max) = if kind == JointKind::Continuous {
            (Real::NEG_INFINITY, Real::INFINITY)
        } else {
            if lim.lower == 0.0 && lim.upper == 0.0 && lim.velocity == 0.0 {
                return Err(self.invalid(
                    element,
                    "a revolute or prismatic joint needs <limit lower upper velocity>",
                ));
            }
            if lim.lower > lim.upper {
                return Err(self.invalid(
                    element,
                    format!("<limit> lower {} is above upper {}", lim.lower, lim.upper),
                ));
            }
            // 1e306 m is finite in the file, and not once in mm
            for (what, v) in [("lower", lim.lower), ("upper", lim.upper)] {
                if !(v * scale).is_finite() {
                    return Err(self.invalid(
                        element.clone(),
                        format!("attribute `{what}` of <limit>: {v:e} m is too large (not a finite number of mm)"),
                    ));
                }
            }
            (lim.lower * scale, lim.upper * scale)
        };
        // Effort: N·m → N·mm for a rotation, N stays N for a translation.
        let effort_scale = if kind.is_prismatic() { 1.0 } else { MM_PER_M };
        if lim.effort * effort_scale > MAX_EFFORT {
            return Err(self.invalid(
                element,
                format!(
                    "attribute `effort` of <limit>: {:e} is above the largest effort read, {MAX_EFFORT:e} N·mm or N",
                    lim.effort
                ),
            ));
        }
        Ok(Joint {
            name: j.name.clone(),
            kind,
            origin,
            axis,
            limits: JointLimits {
                min,
                max,
                velocity: lim.velocity * scale,
                effort: (lim.effort > 0.0).then_some(lim.effort * effort_scale),
            },
        })
    }

    /// Put `link` (at `link_in_body` in body `b`) into the body, with the
    /// off-chain links hanging on it.
    #[allow(clippy::too_many_arguments)]
    fn attach(
        &mut self,
        robot: &urdf_rs::Robot,
        link_index: &HashMap<&str, usize>,
        children: &[Vec<usize>],
        on_path: &[bool],
        link: usize,
        b: usize,
        link_in_body: Iso3,
        bodies: &mut [Body],
    ) -> Result<(), UrdfError> {
        let l = &robot.links[link];
        let inertial = self.inertial(l)?;
        bodies[b].inertial = bodies[b]
            .inertial
            .merged(&inertial.transformed(&link_in_body));
        let collision = l
            .collision
            .iter()
            .map(|c| self.geometry(&l.name, &c.geometry, &c.origin, true))
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .flatten()
            .collect();
        let mut visual = Vec::new();
        for v in &l.visual {
            if let Some(g) = self.geometry(&l.name, &v.geometry, &v.origin, false)? {
                visual.push(g);
            }
        }
        bodies[b].links.push(Link {
            name: l.name.clone(),
            link_in_body,
            collision,
            visual,
        });
        for &ji in &children[link] {
            if on_path[ji] {
                continue;
            }
            let j = &robot.joints[ji];
            self.check_supported(j)?;
            let mut pose = link_in_body * pose_to_iso(&j.origin);
            if is_moving(&j.joint_type) {
                // A branch off the chain (e.g. gripper fingers in the arm's
                // URDF): it rides along at its zero (or nearest limit).
                let q = if j.joint_type == urdf_rs::JointType::Continuous {
                    0.0
                } else {
                    0.0f64.clamp(
                        j.limit.lower.min(j.limit.upper),
                        j.limit.upper.max(j.limit.lower),
                    )
                };
                let axis =
                    na::Unit::try_new(Vec3::from(j.axis.xyz.0), 1e-12).unwrap_or(Vec3::x_axis());
                if j.joint_type == urdf_rs::JointType::Prismatic {
                    pose *= Iso3::translation(
                        axis.x * q * MM_PER_M,
                        axis.y * q * MM_PER_M,
                        axis.z * q * MM_PER_M,
                    );
                } else {
                    pose *= Iso3::from_parts(
                        na::Translation3::identity(),
                        Rot3::from_axis_angle(&axis, q),
                    );
                }
                self.notes.push(format!(
                    "{}: joint `{}` is not on the chain to the flange; it is held at {q}",
                    self.file.display(),
                    j.name
                ));
            }
            let c = link_index[j.child.link.as_str()];
            self.attach(robot, link_index, children, on_path, c, b, pose, bodies)?;
        }
        Ok(())
    }

    fn inertial(&self, l: &urdf_rs::Link) -> Result<Inertial, UrdfError> {
        let i = &l.inertial;
        let element = format!("<link name=\"{}\"> <inertial>", l.name);
        let t = &i.inertia;
        let m = Mat3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        );
        if !i.mass.value.is_finite() || i.mass.value < 0.0 {
            return Err(self.invalid(
                element,
                format!("<mass value> {} must be ≥ 0", i.mass.value),
            ));
        }
        if m.iter().any(|v| !v.is_finite()) || t.ixx < 0.0 || t.iyy < 0.0 || t.izz < 0.0 {
            return Err(self.invalid(element, "<inertia> diagonal must be finite and ≥ 0"));
        }
        let frame = pose_to_iso(&i.origin);
        let r = frame.rotation.to_rotation_matrix().into_inner();
        Ok(Inertial {
            mass: i.mass.value,
            com: frame.translation.vector,
            // kg·m² → kg·mm²
            inertia: r * m * r.transpose() * (MM_PER_M * MM_PER_M),
        })
    }

    /// A shape; `None` for unreadable visual geometry (noted once).
    fn geometry(
        &mut self,
        link: &str,
        g: &urdf_rs::Geometry,
        origin: &urdf_rs::Pose,
        collision: bool,
    ) -> Result<Option<Geometry>, UrdfError> {
        if self.options.geometry == GeometryLoading::None {
            return Ok(None);
        }
        let what = if collision { "<collision>" } else { "<visual>" };
        let element = format!("<link name=\"{link}\"> {what}");
        let positive = |v: Real, name: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(v * MM_PER_M)
            } else {
                Err(self.invalid(element.clone(), format!("{name} must be > 0, got {v}")))
            }
        };
        let shape = match g {
            urdf_rs::Geometry::Box { size } => Shape::Box {
                half_extents: Vec3::new(
                    positive(size.0[0], "<box size> x")?,
                    positive(size.0[1], "<box size> y")?,
                    positive(size.0[2], "<box size> z")?,
                ) * 0.5,
            },
            urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
                radius: positive(*radius, "<cylinder radius>")?,
                half_length: positive(*length, "<cylinder length>")? * 0.5,
            },
            urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
                radius: positive(*radius, "<capsule radius>")?,
                half_length: positive(*length, "<capsule length>")? * 0.5,
            },
            urdf_rs::Geometry::Sphere { radius } => Shape::Sphere {
                radius: positive(*radius, "<sphere radius>")?,
            },
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let scale =
                    Vec3::from(scale.as_ref().map(|s| s.0).unwrap_or([1.0, 1.0, 1.0])) * MM_PER_M;
                let path = match self.resolve(link, filename) {
                    Ok(p) => p,
                    Err(e) if collision => return Err(e),
                    Err(_) => {
                        self.skipped_visuals.push(filename.clone());
                        return Ok(None);
                    }
                };
                match TriMesh::load(&path, scale) {
                    Ok(m) => Shape::Mesh(Arc::new(m)),
                    Err(source) if collision => {
                        return Err(UrdfError::CollisionMesh {
                            file: self.file.to_path_buf(),
                            line: self.mesh_line(link, filename),
                            link: link.to_string(),
                            message: format!("collision mesh `{filename}`"),
                            source: Box::new(source),
                        })
                    }
                    Err(_) => {
                        self.skipped_visuals.push(filename.clone());
                        return Ok(None);
                    }
                }
            }
        };
        Ok(Some(Geometry {
            shape,
            shape_in_link: pose_to_iso(origin),
        }))
    }

    /// A mesh file name of the URDF as a path: `package://NAME/rest`
    /// through the package paths, `file://` and relative names from the
    /// URDF's folder.
    fn resolve(&self, link: &str, uri: &str) -> Result<PathBuf, UrdfError> {
        if let Some(rest) = uri.strip_prefix("package://") {
            let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
            let mut searched = Vec::new();
            let ros: Vec<PathBuf> = self
                .options
                .ros_package_path
                .as_ref()
                .map(|p| {
                    std::env::split_paths(p)
                        .filter(|d| !d.as_os_str().is_empty())
                        .collect()
                })
                .unwrap_or_default();
            for dir in self.options.package_paths.iter().chain(ros.iter()) {
                // A package is a folder NAME in a listed folder, or the
                // listed folder itself when it is named NAME (as ROS allows).
                let mut candidates = vec![dir.join(package)];
                if dir.file_name().and_then(|n| n.to_str()) == Some(package) {
                    candidates.push(dir.clone());
                }
                for c in candidates {
                    if c.is_dir() {
                        return Ok(c.join(inner));
                    }
                    searched.push(c);
                }
            }
            return Err(UrdfError::PackageNotFound {
                file: self.file.to_path_buf(),
                line: self.mesh_line(link, uri),
                link: link.to_string(),
                uri: uri.to_string(),
                package: package.to_string(),
                searched: searched.into_boxed_slice(),
            });
        }
        let plain = uri.strip_prefix("file://").unwrap_or(uri);
        let p = Path::new(plain);
        Ok(if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        })
    }
}

/// A moving joint under `link` (directly or through fixed joints) other
/// than `except`: its name.
fn moving_beside(
    robot: &urdf_rs::Robot,
    link: usize,
    except: usize,
    children: &[Vec<usize>],
    link_index: &HashMap<&str, usize>,
) -> Option<String> {
    let mut stack: Vec<usize> = children[link].clone();
    while let Some(ji) = stack.pop() {
        if ji == except {
            continue;
        }
        let j = &robot.joints[ji];
        if is_moving(&j.joint_type) {
            return Some(j.name.clone());
        }
        stack.extend(&children[link_index[j.child.link.as_str()]]);
    }
    None
}

fn is_moving(t: &urdf_rs::JointType) -> bool {
    matches!(
        t,
        urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
    )
}

/// Turn a urdf-rs error into one naming the element: the whole document
/// failed, so each top-level `<link>` and `<joint>` is read alone and the
/// first one that fails is the culprit.
fn locate_malformed(text: &str, file: &Path, error: urdf_rs::UrdfError) -> UrdfError {
    let message = error.to_string();
    for (start, end) in top_level_elements(text) {
        let slice = &text[start..end];
        let probe = format!("<robot name=\"probe\">{slice}</robot>");
        if let Err(e) = urdf_rs::read_from_string(&probe) {
            let tag_end = slice
                .find(['>', ' ', '\n', '\t', '/'])
                .unwrap_or(slice.len());
            let tag = &slice[1..tag_end.max(1)];
            let element = match attribute(slice, "name") {
                Some(name) => format!("<{tag} name=\"{name}\">"),
                None => format!("<{tag}> (without a name)"),
            };
            let (message, at) = malformed_words(&e.to_string(), slice);
            return UrdfError::MalformedElement {
                file: file.to_path_buf(),
                element,
                line: line_of(text, start + at),
                message,
            };
        }
    }
    UrdfError::Malformed {
        file: file.to_path_buf(),
        message,
    }
}

/// Attributes whose values are numbers (one or several).
const NUMERIC: &[&str] = &[
    "value",
    "xyz",
    "rpy",
    "ixx",
    "ixy",
    "ixz",
    "iyy",
    "iyz",
    "izz",
    "lower",
    "upper",
    "velocity",
    "effort",
    "size",
    "radius",
    "length",
    "scale",
    "multiplier",
    "offset",
    "damping",
    "friction",
];

/// urdf-rs's message about `element` in words, without the XML and serde
/// libraries' prefixes, and the byte offset in it of the attribute at
/// fault when it can be found: a number attribute that does not read, or
/// the `type` of an unknown variant.
fn malformed_words(message: &str, element: &str) -> (String, usize) {
    let message = message.trim();
    let message = message.strip_prefix("custom: ").unwrap_or(message);
    if message.contains("invalid float literal") {
        // the first numeric attribute whose value is not numbers
        let mut from = 0;
        while let Some(i) = element[from..].find("=\"") {
            let eq = from + i;
            let name_start = element[..eq]
                .rfind(|c: char| c.is_whitespace() || c == '<')
                .map_or(0, |k| k + 1);
            let name = &element[name_start..eq];
            let value_start = eq + 2;
            let Some(len) = element[value_start..].find('"') else {
                break;
            };
            let value = &element[value_start..value_start + len];
            if NUMERIC.contains(&name)
                && value.split_whitespace().any(|t| t.parse::<f64>().is_err())
            {
                let tag_start = element[..name_start].rfind('<').unwrap_or(0);
                let tag = element[tag_start + 1..]
                    .split(|c: char| c.is_whitespace() || c == '>' || c == '/')
                    .next()
                    .unwrap_or("");
                return (
                    format!("attribute `{name}` of <{tag}>: \"{value}\" is not a number"),
                    name_start,
                );
            }
            from = value_start + len;
        }
        return ("a number attribute does not read as a number".into(), 0);
    }
    if let Some(rest) = message.strip_prefix("missing field ") {
        return (format!("the attribute or element {rest} is missing"), 0);
    }
    if let Some(rest) = message.strip_prefix("unknown variant ") {
        let (value, expected) = rest.split_once(", expected ").unwrap_or((rest, ""));
        let at = element.find("type=").unwrap_or(0);
        return (
            format!(
                "attribute `type`: unknown value {}; expected {}",
                value.replace('`', "\""),
                expected.replace('`', "\"")
            ),
            at,
        );
    }
    (message.to_string(), 0)
}

/// 1-based line of byte `at`.
fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].matches('\n').count() + 1
}

/// The byte range of the top-level `<tag name="name">`.
fn find_element(text: &str, tag: &str, name: &str) -> Option<(usize, usize)> {
    top_level_elements(text).into_iter().find(|&(start, end)| {
        let slice = &text[start..end];
        slice[1..].starts_with(tag)
            && slice[1 + tag.len()..].starts_with(|c: char| c.is_whitespace() || c == '>')
            && attribute(slice, "name") == Some(name)
    })
}

/// The line of an element named as the errors name it (`<joint
/// name="j1">`, `<link name="b"> <collision>`): the line of the first
/// part the element or the message names (`<limit`, `<axis`, `<mass`,
/// `<box`) inside it, else the element's own line; `None` when the text
/// has no such element (`<robot>`).
fn element_line(text: &str, element: &str, message: &str) -> Option<usize> {
    if element == "<robot>" {
        return text.find("<robot").map(|at| line_of(text, at));
    }
    let rest = element.strip_prefix('<')?;
    let tag_end = rest.find([' ', '>'])?;
    let tag = &rest[..tag_end];
    let name = attribute(element, "name")?;
    let (start, end) = find_element(text, tag, name)?;
    let slice = &text[start..end];
    // the sub-elements named, most precise last: `<collision>` then `<box`
    let after = element.find('>').map_or("", |i| &element[i + 1..]);
    let mut at = start;
    let mut from = 1;
    for part in [after, message] {
        if let Some(sub) = part.split('<').nth(1) {
            let sub = sub.split([' ', '>']).next().unwrap_or("");
            if let Some(i) = slice[from..].find(&format!("<{sub}")) {
                from += i;
                at = start + from;
            }
        }
    }
    Some(line_of(text, at))
}

/// The first `name="..."` attribute in the start tag of `element`.
fn attribute<'t>(element: &'t str, name: &str) -> Option<&'t str> {
    let tag_end = element.find('>')?;
    let tag = &element[..tag_end];
    let mut from = 0;
    while let Some(i) = tag[from..].find(name) {
        let at = from + i;
        let before_ok = at > 0 && tag.as_bytes()[at - 1].is_ascii_whitespace();
        let rest = tag[at + name.len()..].trim_start();
        if before_ok {
            if let Some(rest) = rest.strip_prefix('=') {
                let rest = rest.trim_start();
                let quote = rest.chars().next()?;
                if quote == '"' || quote == '\'' {
                    let value = &rest[1..];
                    return value.find(quote).map(|e| &value[..e]);
                }
            }
        }
        from = at + name.len();
    }
    None
}

/// Byte ranges of the `<link>` and `<joint>` elements directly inside the
/// root element.
fn top_level_elements(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut depth = 0usize;
    let mut open: Option<(usize, bool)> = None;
    let mut i = 0;
    while let Some(off) = text[i..].find('<') {
        let at = i + off;
        let rest = &text[at..];
        if rest.starts_with("<!--") {
            i = rest.find("-->").map(|e| at + e + 3).unwrap_or(text.len());
            continue;
        }
        if rest.starts_with("<?") || rest.starts_with("<!") {
            i = rest.find('>').map(|e| at + e + 1).unwrap_or(text.len());
            continue;
        }
        // Find the tag end, skipping quoted attribute values.
        let mut j = at + 1;
        let mut quote = None;
        while j < bytes.len() {
            let c = bytes[j];
            match quote {
                Some(q) if c == q => quote = None,
                Some(_) => {}
                None if c == b'"' || c == b'\'' => quote = Some(c),
                None if c == b'>' => break,
                None => {}
            }
            j += 1;
        }
        let tag_end = (j + 1).min(text.len());
        let closing = rest.starts_with("</");
        let self_closing = bytes.get(j.saturating_sub(1)) == Some(&b'/');
        if closing {
            depth = depth.saturating_sub(1);
            if depth == 1 {
                if let Some((start, true)) = open.take() {
                    out.push((start, tag_end));
                }
            }
        } else {
            let name_end = rest[1..]
                .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
                .map(|e| e + 1)
                .unwrap_or(rest.len());
            let name = &rest[1..name_end];
            let wanted = name == "link" || name == "joint";
            if depth == 1 {
                if self_closing {
                    if wanted {
                        out.push((at, tag_end));
                    }
                } else {
                    open = Some((at, wanted));
                }
            }
            if !self_closing {
                depth += 1;
            }
        }
        i = tag_end;
    }
    out
}
