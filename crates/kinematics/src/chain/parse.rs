//! From a parsed URDF robot to a [`SerialChain`]: the tree checked (names, parents, cycles,
//! root), every joint's numbers checked, the path from base to tool found and its fixed joints
//! folded into the movable joints' transforms.

use std::collections::HashMap;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use urdf_rs::{Joint, JointType, Robot};

use super::error::check_number;
use super::{ChainJoint, JointKind, MAX_DOF, SerialChain};
use crate::ChainError;

/// At most this many root links are named in [`ChainError::NoUniqueRoot`].
const MAX_NAMED_ROOTS: usize = 10;

/// Builds the chain from `base` (default: the unique root) to `tool`.
pub(super) fn build(robot: &Robot, base: Option<&str>, tool: &str) -> Result<SerialChain, ChainError> {
    let mut index: HashMap<&str, usize> = HashMap::with_capacity(robot.links.len());
    for (i, l) in robot.links.iter().enumerate() {
        if index.insert(l.name.as_str(), i).is_some() {
            return Err(ChainError::DuplicateName { element: "link", name: l.name.clone() });
        }
    }
    let mut joint_names: HashMap<&str, ()> = HashMap::with_capacity(robot.joints.len());
    // For each link, the joint whose child it is and that joint's parent link.
    let mut parent: Vec<Option<(usize, usize)>> = vec![None; robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        if joint_names.insert(j.name.as_str(), ()).is_some() {
            return Err(ChainError::DuplicateName { element: "joint", name: j.name.clone() });
        }
        check_joint_numbers(j)?;
        let find = |link: &str| {
            index.get(link).copied().ok_or_else(|| ChainError::MissingLink {
                referenced_by: format!("joint {:?}", j.name),
                link: link.to_owned(),
            })
        };
        let p = find(&j.parent.link)?;
        let c = find(&j.child.link)?;
        if p == c {
            return Err(ChainError::Cycle { link: j.child.link.clone() });
        }
        if let Some((first, _)) = parent[c] {
            return Err(ChainError::TwoParents {
                link: j.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: j.name.clone(),
            });
        }
        parent[c] = Some((ji, p));
    }
    check_acyclic(robot, &parent)?;
    let base = match base {
        Some(name) => *index.get(name).ok_or_else(|| ChainError::MissingLink {
            referenced_by: "base link".to_owned(),
            link: name.to_owned(),
        })?,
        None => {
            let roots: Vec<usize> = (0..robot.links.len()).filter(|&i| parent[i].is_none()).collect();
            match roots.as_slice() {
                [root] => *root,
                _ => {
                    let names = roots.iter().take(MAX_NAMED_ROOTS).map(|&i| robot.links[i].name.clone());
                    return Err(ChainError::NoUniqueRoot { roots: names.collect() });
                }
            }
        }
    };
    let tool_index = *index.get(tool).ok_or_else(|| ChainError::MissingLink {
        referenced_by: "tool link".to_owned(),
        link: tool.to_owned(),
    })?;
    // The path from the tool up to the base; it ends since the parents have no cycle.
    let mut path = Vec::new();
    let mut cur = tool_index;
    while cur != base {
        let Some((j, p)) = parent[cur] else {
            return Err(ChainError::Unreachable {
                base: robot.links[base].name.clone(),
                tool: tool.to_owned(),
            });
        };
        path.push(&robot.joints[j]);
        cur = p;
    }
    path.reverse();
    fold(path, &robot.links[base].name, tool)
}

/// Folds the fixed joints of `path` (base outwards) into the movable ones.
fn fold(path: Vec<&Joint>, base: &str, tool: &str) -> Result<SerialChain, ChainError> {
    let movable = path.iter().filter(|j| j.joint_type != JointType::Fixed).count();
    let mut joints = Vec::with_capacity(movable.min(MAX_DOF));
    let mut names = Vec::with_capacity(movable.min(MAX_DOF));
    let mut limits = Vec::with_capacity(movable.min(MAX_DOF));
    let mut acc = Isometry3::identity();
    for j in path {
        let origin = acc * origin(j);
        let kind = match j.joint_type {
            JointType::Fixed => {
                acc = origin;
                continue;
            }
            JointType::Revolute => JointKind::Revolute,
            JointType::Continuous => JointKind::Continuous,
            JointType::Prismatic => JointKind::Prismatic,
            ref other => {
                let kind = format!("{other:?}").to_lowercase();
                return Err(ChainError::UnsupportedJoint { joint: j.name.clone(), kind });
            }
        };
        if joints.len() == MAX_DOF {
            return Err(ChainError::Dof { count: movable, max: MAX_DOF });
        }
        let axis = Unit::new_normalize(Vector3::from(j.axis.xyz.0));
        joints.push(ChainJoint { origin, axis, kind });
        names.push(j.name.clone());
        limits.push(match kind {
            JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
            JointKind::Revolute | JointKind::Prismatic => (j.limit.lower, j.limit.upper),
        });
        acc = Isometry3::identity();
    }
    if joints.is_empty() {
        return Err(ChainError::Dof { count: 0, max: MAX_DOF });
    }
    Ok(SerialChain {
        joints,
        names,
        limits,
        tool: acc,
        base_link: base.to_owned(),
        tool_link: tool.to_owned(),
    })
}

/// The joint's origin: translation `xyz`, then rotation `Rz(yaw) Ry(pitch) Rx(roll)`.
fn origin(j: &Joint) -> Isometry3<f64> {
    let [x, y, z] = j.origin.xyz.0;
    let [roll, pitch, yaw] = j.origin.rpy.0;
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(roll, pitch, yaw))
}

/// Checks the joint's origin, and the axis and limits of the types that use them.
fn check_joint_numbers(j: &Joint) -> Result<(), ChainError> {
    let element = || format!("joint {:?}", j.name);
    for &v in j.origin.xyz.iter() {
        check_number(element, "origin xyz", v)?;
    }
    for &v in j.origin.rpy.iter() {
        check_number(element, "origin rpy", v)?;
    }
    let movable = matches!(j.joint_type, JointType::Revolute | JointType::Continuous | JointType::Prismatic);
    if movable {
        for &v in j.axis.xyz.iter() {
            check_number(element, "axis xyz", v)?;
        }
        if Vector3::from(j.axis.xyz.0).norm() < 1e-9 {
            return Err(ChainError::ZeroAxis { joint: j.name.clone(), axis: j.axis.xyz.0 });
        }
    }
    if matches!(j.joint_type, JointType::Revolute | JointType::Prismatic) {
        let (lower, upper) = (j.limit.lower, j.limit.upper);
        check_number(element, "limit lower", lower)?;
        check_number(element, "limit upper", upper)?;
        if lower >= upper {
            return Err(ChainError::Limits { joint: element(), lower, upper });
        }
    }
    Ok(())
}

/// Fails if following parents from some link leads back to a link already on the walk.
fn check_acyclic(robot: &Robot, parent: &[Option<(usize, usize)>]) -> Result<(), ChainError> {
    const NEW: u8 = 0;
    const WALKING: u8 = 1;
    const DONE: u8 = 2;
    let mut state = vec![NEW; parent.len()];
    for start in 0..parent.len() {
        if state[start] != NEW {
            continue;
        }
        let mut cur = start;
        loop {
            state[cur] = WALKING;
            let Some((_, p)) = parent[cur] else { break };
            match state[p] {
                NEW => cur = p,
                WALKING => return Err(ChainError::Cycle { link: robot.links[p].name.clone() }),
                _ => break,
            }
        }
        let mut cur = start;
        while state[cur] == WALKING {
            state[cur] = DONE;
            match parent[cur] {
                Some((_, p)) => cur = p,
                None => break,
            }
        }
    }
    Ok(())
}
