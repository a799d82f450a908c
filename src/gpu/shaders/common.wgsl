// Shared by every pass: the linear index of an invocation over a grid of workgroups that may be
// two-dimensional (more than 65535 workgroups), each of WORKGROUP invocations.
const WORKGROUP: u32 = 64u;

fn linear_index(wid: vec3<u32>, nwg: vec3<u32>, lid: u32) -> u32 {
    return (wid.y * nwg.x + wid.x) * WORKGROUP + lid;
}
