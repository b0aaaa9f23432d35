mod common;
#[path = "dbg/params.rs"]
mod ap;
use stride_phase::*;
use stride_polygon::Side;
#[test]
fn dbg_case() {
    let p = ap::case20();
    let field = p.field();
    let plane = solve(&field, &NiOptions::default()).unwrap();
    println!("crit {:?}", plane.critical_points);
    for b in &plane.branches { println!("{:?} {:?} {:?} n={} {:?} b0={} b1={}", b.role, b.control, b.s_range(), b.nodes.len(), b.termination, b.nodes[0].b, b.nodes.last().unwrap().b); }
    let st = plane.outcome.feasible().unwrap();
    println!("T {} start {} end {} imax {} fmax {} sw {:?}", st.step_time, st.sdot_start, st.sdot_end, st.sdot_i_max, st.sdot_f_max, st.switch_points);
    let mut worst = 0.0f64;
    for q in &st.samples {
        let r = field.region(q.s, if q.s <= 0.6574816910340291 { Side::Before } else { Side::After });
        let ok = r.contains(q.a, q.b, 1e-7);
        if !ok { let sl = r.slice(q.b); println!("viol s={} b={} a={} bmax={:?} slice={:?} {:?}", q.s, q.b, q.a, r.b_max(), sl.map(|x|(x.a_min,x.a_max)), q.control); }
        worst = worst.max(q.b - r.b_max().unwrap());
    }
    println!("worst excess {worst}");
    let r = solve_reachability(&field, &ReachOptions{intervals: 4000, boundary: Boundary::Periodic}).unwrap();
    let r = r.feasible().unwrap();
    println!("reach T {} start {} imax {} fmax {}", r.step_time, r.sdot_start, r.sdot_i_max, r.sdot_f_max);
    for k in (0..r.s.len()).step_by(200) { 
        let s = r.s[k];
        // NI profile b at s
        let nb = st.samples.iter().min_by(|a, b| (a.s - s).abs().total_cmp(&(b.s - s).abs())).unwrap();
        println!("s {:.4} reach b {:.6} ni b {:.6} (at {:.4})", s, r.b[k], nb.b, nb.s);
    }
}
