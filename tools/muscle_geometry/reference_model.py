"""The reference model: MyoSuite's MyoArm (MoBL-ARMS) in MuJoCo, with the repairs of
:mod:`.repairs`, posed from our coordinates. Lengths (m), moment arms (m/rad, r = -dL/dq ours),
path points and the line of action at the elbow. mujoco, myosuite and myo_sim are imported only
here."""
from __future__ import annotations

import importlib.metadata
import importlib.util
import os
import pathlib
import tempfile

import numpy as np

from .coordinates import COORDINATE_MAP, IDX, MUSCLES
from .repairs import DROP_SIDESITE, HEAD_CONTACT, XML_PATCHES, head_contact_patches

REFERENCE_FILE = "myosuite/envs/myo/assets/arm/myoarm.xml"
CITATION = ("Holzbaur KRS, Murray WM, Delp SL (2005) Ann Biomed Eng 33:829-840 (MoBL-ARMS), "
            "as packaged in MyoSuite (Caggiano et al. 2022)")

# Bodies of the forearm subtree (everything the elbow carries) are found from the tree;
# this is its root.
FOREARM_ROOT = "ulna"


class Reference:
    """MyoArm in MuJoCo, posed from our coordinates."""

    def __init__(self, patched: bool = True):
        import mujoco  # heavy dependency: only here

        self.mj = mujoco
        spec = importlib.util.find_spec("myosuite")
        sim = importlib.util.find_spec("myo_sim")
        if spec is None or sim is None:
            raise SystemExit("myosuite and myo-sim must be installed (see tools/requirements-fit.txt)")
        arm_dir = pathlib.Path(list(spec.submodule_search_locations)[0]) / "envs" / "myo" / "assets" / "arm"
        models_dir = pathlib.Path(list(sim.submodule_search_locations)[0]) / "models"
        # myoarm.xml includes ../myo_sim/...; the myo_sim package holds those files in models/.
        # Lay out arm/ (the XML, its assets: links, or patched copies) beside myo_sim -> models
        # in a temporary directory.
        self.patched = patched
        self._tmp = tempfile.TemporaryDirectory(prefix="myoarm_")
        root = pathlib.Path(self._tmp.name)
        (root / "arm" / "assets").mkdir(parents=True)
        os.symlink(arm_dir / "myoarm.xml", root / "arm" / "myoarm.xml")
        self.applied_patches = []
        contact_patches = head_contact_patches((arm_dir / "assets" / "myoarm_body.xml").read_text()) if patched else []
        for src in sorted((arm_dir / "assets").iterdir()):
            patches = [p for p in XML_PATCHES + tuple(contact_patches) if p[0] == src.name] if patched else []
            if not patches:
                os.symlink(src, root / "arm" / "assets" / src.name)
                continue
            text = src.read_text()
            for _file, old, new, why in patches:
                if text.count(old) != 1:
                    raise SystemExit(f"patch target not found exactly once in {src.name}: {old!r}")
                text = text.replace(old, new)
                if (_file, old, new, why) in XML_PATCHES:
                    self.applied_patches.append(why)
            (root / "arm" / "assets" / src.name).write_text(text)
        os.symlink(models_dir, root / "myo_sim")
        self.m = mujoco.MjModel.from_xml_path(str(root / "arm" / "myoarm.xml"))
        self.d = mujoco.MjData(self.m)
        m = self.m
        if m.njnt != 38 or m.nu != 63:
            raise SystemExit(f"unexpected reference: {m.njnt} joints, {m.nu} actuators (expected 38, 63)")
        self.versions = {
            "myosuite": importlib.metadata.version("MyoSuite"),
            "myo_sim": importlib.metadata.version("myo-sim"),
            "mujoco": mujoco.__version__,
        }
        self.model_name = m.names[: m.names.index(b"\0")].decode() if m.names else "MyoArm"
        self.jnt = {m.joint(j).name: j for j in range(m.njnt)}
        for name, (ref, *_rest) in COORDINATE_MAP.items():
            if ref not in self.jnt or int(m.jnt_type[self.jnt[ref]]) != int(mujoco.mjtJoint.mjJNT_HINGE):
                raise SystemExit(f"reference joint {ref} (for {name}) missing or not a hinge")
        if m.nq != m.nv:
            raise SystemExit("reference has non-hinge joints; the qpos/dof identity used here fails")
        # Equality constraints of the joint kind: q[j1] = c0 + c1 q[j2] + ... (polycoef).
        self.joint_equalities = []
        for k in range(m.neq):
            if int(m.eq_type[k]) != int(mujoco.mjtEq.mjEQ_JOINT) or not m.eq_active0[k]:
                continue
            c = np.array(m.eq_data[k][:5])
            if np.any(np.abs(c[2:]) > 0):
                raise SystemExit("non-linear joint coupling in the reference: not handled")
            self.joint_equalities.append((int(m.eq_obj1id[k]), int(m.eq_obj2id[k]), c))
        self.body_of_site = m.site_bodyid
        self.body_of_geom = m.geom_bodyid
        # The forearm subtree.
        root_id = m.body(FOREARM_ROOT).id
        self.forearm_bodies = set()
        for b in range(m.nbody):
            a = b
            while a > 0 and a != root_id:
                a = m.body_parentid[a]
            if a == root_id:
                self.forearm_bodies.add(b)
        self.humerus = m.body("humerus").id
        self.thorax = m.body("thorax").id
        self.act = {ours: m.actuator(ref).id for ours, ref in MUSCLES.items()}
        self.tendon = {ours: int(m.actuator_trnid[self.act[ours], 0]) for ours in MUSCLES}
        self._orig_wrap_prm = m.wrap_prm.copy()
        self.dropped_sidesites = []
        for ours, geoms in DROP_SIDESITE.items():
            t = self.tendon[ours]
            for k in range(m.tendon_adr[t], m.tendon_adr[t] + m.tendon_num[t]):
                if int(m.wrap_type[k]) in (int(mujoco.mjtWrap.mjWRAP_SPHERE), int(mujoco.mjtWrap.mjWRAP_CYLINDER)) \
                        and m.geom(m.wrap_objid[k]).name in geoms and m.wrap_prm[k] >= 0:
                    self.dropped_sidesites.append((ours, m.geom(m.wrap_objid[k]).name, m.site(int(m.wrap_prm[k])).name, k))
        if len(self.dropped_sidesites) != sum(len(g) for g in DROP_SIDESITE.values()):
            raise SystemExit(f"side sites to drop not all found: {self.dropped_sidesites}")
        self.set_sidesites(original=not patched)
        if not patched:
            self.dropped_sidesites = []
        # Head contact (HEAD_CONTACT): (actuator, gear, contact tendon, straight-span tendon).
        self.contacts, contact_repairs = [], []
        for ours, (geom, before, after) in (HEAD_CONTACT.items() if patched else ()):
            g, site = m.geom(geom).id, m.site(f"{ours}_headcontact_site").id
            if int(m.geom_type[g]) != int(mujoco.mjtGeom.mjGEOM_SPHERE) or m.site_bodyid[site] != m.geom_bodyid[g] \
                    or np.linalg.norm(m.site_pos[site] - m.geom_pos[g]) >= m.geom_size[g, 0]:
                raise SystemExit(f"head contact of {ours}: side site not inside the sphere {geom}")
            # The muscle's own path must run before -> geom -> after (P2 removed for BIClong).
            t = self.tendon[ours]
            objs = [(int(m.wrap_type[k]), int(m.wrap_objid[k])) for k in range(m.tendon_adr[t], m.tendon_adr[t] + m.tendon_num[t])]
            span = [(int(mujoco.mjtWrap.mjWRAP_SITE), m.site(before).id), (int(mujoco.mjtWrap.mjWRAP_SPHERE), g),
                    (int(mujoco.mjtWrap.mjWRAP_SITE), m.site(after).id)]
            if not any(objs[k:k + 3] == span for k in range(len(objs) - 2)):
                raise SystemExit(f"head contact of {ours}: its path does not run {before} -> {geom} -> {after}")
            a = self.act[ours]
            self.contacts.append((a, float(m.actuator_gear[a, 0]), m.tendon(f"{ours}_headcontact").id, m.tendon(f"{ours}_headspan").id))
            contact_repairs.append(
                f"{ours}: span {before} -> {after} kept on the sphere {geom} (where the straight span clears it, "
                "the shortest path touching it: MuJoCo's inside wrap)")
        self.repairs = ([f"{mu}: side site {site} of {geom} dropped" for mu, geom, site, _k in self.dropped_sidesites]
                        + self.applied_patches + contact_repairs)
        self._moment = np.zeros((m.nu, m.nv))
        self.C = self._coupling_matrix()

    def set_sidesites(self, original: bool):
        """Use the XML's side sites (original=True) or the sanitized wraps (default)."""
        self.m.wrap_prm[:] = self._orig_wrap_prm
        if not original:
            for *_names, k in self.dropped_sidesites:
                self.m.wrap_prm[k] = -1

    def qpos(self, x) -> np.ndarray:
        """The reference's joint vector for our 7 coordinates x (rad)."""
        m = self.m
        q = m.qpos0.copy()
        for name, (ref, sign, offset, plus) in COORDINATE_MAP.items():
            v = sign * x[IDX[name]] + offset
            for other, c in plus.items():
                v += c * x[IDX[other]]
            q[m.jnt_qposadr[self.jnt[ref]]] = v
        for _ in range(2):  # dependent joints; two passes would also resolve a chain of two
            for j1, j2, c in self.joint_equalities:
                q[m.jnt_qposadr[j1]] = c[0] + c[1] * q[m.jnt_qposadr[j2]]
        return q

    def _coupling_matrix(self) -> np.ndarray:
        """dq_ref/dx (nv x 7): the map is affine, so unit differences are exact."""
        q0 = self.qpos(np.zeros(7))
        return np.stack([self.qpos(np.eye(7)[k]) - q0 for k in range(7)], axis=1)

    def pose(self, x):
        mj, m, d = self.mj, self.m, self.d
        d.qpos[:] = self.qpos(np.asarray(x, dtype=float))
        mj.mj_kinematics(m, d)
        mj.mj_comPos(m, d)
        mj.mj_tendon(m, d)
        mj.mj_transmission(m, d)

    def lengths(self) -> np.ndarray:
        """Musculotendon lengths (nu, m) at the current pose, head contact included."""
        L = self.d.actuator_length.copy()
        for a, gear, tc, ts in self.contacts:
            L[a] += gear * (self.d.ten_length[tc] - self.d.ten_length[ts])
        return L

    def moment_arms(self) -> np.ndarray:
        """r = -dL/dx (nu x 7, m/rad) at the current pose, head contact included."""
        m, d = self.m, self.d
        self.mj.mju_sparse2dense(self._moment, d.actuator_moment, d.moment_rownnz, d.moment_rowadr, d.moment_colind)
        for a, gear, tc, ts in self.contacts:
            for t, sign in ((tc, gear), (ts, -gear)):   # rows of the sparse tendon Jacobian
                adr, nnz = m.ten_J_rowadr[t], m.ten_J_rownnz[t]
                self._moment[a, m.ten_J_colind[adr:adr + nnz]] += sign * d.ten_J[adr:adr + nnz]
        return -self._moment @ self.C

    # -- frames and points --------------------------------------------------------------
    def R(self, body) -> np.ndarray:
        b = body if isinstance(body, (int, np.integer)) else self.m.body(body).id
        return self.d.xmat[b].reshape(3, 3)

    def in_thorax(self, p) -> np.ndarray:
        return self.R(self.thorax).T @ (p - self.d.xpos[self.thorax])

    def body_pos(self, name) -> np.ndarray:
        return self.in_thorax(self.d.xpos[self.m.body(name).id])

    def anchor(self, joint) -> np.ndarray:
        return self.in_thorax(self.d.xanchor[self.jnt[joint]])

    def rel_rot(self, body) -> np.ndarray:
        """Orientation of a body relative to the thorax."""
        return self.R(self.thorax).T @ self.R(body)

    def path(self, muscle):
        """Path points (world) and the body each lies on, wrap tangent points included."""
        m, d = self.m, self.d
        t = self.tendon[muscle]
        adr, num = d.ten_wrapadr[t], d.ten_wrapnum[t]
        obj = d.wrap_obj.reshape(-1)[adr:adr + num]
        xyz = d.wrap_xpos.reshape(-1, 3)[adr:adr + num]
        pts, bodies = [], []
        # Sites and geoms are told apart from the static wrap list, in order.
        sites = [int(m.wrap_objid[k]) for k in range(m.tendon_adr[t], m.tendon_adr[t] + m.tendon_num[t])
                 if int(m.wrap_type[k]) == int(self.mj.mjtWrap.mjWRAP_SITE)]
        s = 0
        for o, p in zip(obj, xyz):
            if o == -1:
                bodies.append(int(self.body_of_site[sites[s]]))
                s += 1
            elif o >= 0:
                bodies.append(int(self.body_of_geom[o]))
            else:
                continue  # pulley
            pts.append(p.copy())
        return np.array(pts), bodies

    def line_of_action(self, muscle):
        """(u, p) in the humerus frame: u the unit vector of the force on the forearm subtree
        where the path enters it, pointing to the previous path point; p that entry point,
        from the elbow centre (m). None if the path does not cross the elbow."""
        pts, bodies = self.path(muscle)
        inside = [b in self.forearm_bodies for b in bodies]
        if inside[0] or not any(inside):
            return None
        i = inside.index(True)
        if not all(inside[i:]):
            raise RuntimeError(f"{muscle}: path leaves the forearm after entering it")
        Rh = self.R(self.humerus)
        v = Rh.T @ (pts[i - 1] - pts[i])
        return v / np.linalg.norm(v), Rh.T @ (pts[i] - self.d.xanchor[self.jnt["elbow_flexion"]])



def reference_segments(ref: Reference):
    ref.pose(np.zeros(7))
    sh, el, wr = ref.anchor("shoulder_rot"), ref.anchor("elbow_flexion"), ref.anchor("flexion")
    if np.linalg.norm(ref.anchor("deviation") - wr) > 1e-9:
        raise SystemExit("reference wrist joints not concentric")
    return {"upper_arm_length": float(np.linalg.norm(el - sh)), "forearm_length": float(np.linalg.norm(wr - el))}
