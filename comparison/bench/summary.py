"""bench/summary.json: the headline numbers of a bench run (what the report quotes)."""


def _pick(d, keys):
    return {k: d.get(k) for k in keys}


def build(results, machine, mode):
    s = {"mode": mode, "date": machine.get("date"), "host": machine.get("host"),
         "cpu": machine.get("cpu"), "cpus": machine.get("cpus"),
         "load_at_start": machine.get("load_at_start"), "load_at_end": machine.get("load_at_end"),
         "bench_wall_seconds": machine.get("wall_seconds"),
         "versions": {k: v for k, v in machine.get("versions", {}).items()
                      if k in ("reference", "yade", "siconos", "python", "numpy")},
         "part_wall_seconds": {k: v.get("wall_seconds") for k, v in results.items()}}
    tg = results.get("targets")
    if tg:
        s["targets"] = {"verdicts": tg["rows"], "reference_solves": tg["reference_solves"],
                        "reference_phases": tg.get("reference_phases", []), "yade": tg["yade"]}
    t = results.get("truth")
    if t:
        s["truth"] = {k: _pick(v, ("dt", "tolerance", "duration", "t_break_s", "d_break_m",
                                   "uncertainty", "stopped_moving", "status"))
                      for k, v in t["scenes"].items()}
    w = results.get("work_precision")
    if w:
        s["work_precision"] = {
            k: {"cheapest": [_pick(r, ("group", "level", "setting", "wall_s", "error", "status"))
                             for r in v["cheapest"] if r["group"] in ("reference", "yade")],
                "cheapest_per_law": [_pick(r, ("group", "level", "setting", "wall_s", "error"))
                                     for r in v["cheapest"] if r["group"] not in ("reference", "yade")],
                "speed_ratio_yade_over_reference": [
                    _pick(r, ("level", "reference_s", "yade_s", "yade_over_reference"))
                    for r in v["ratios"] if r["kind"] == "table level"],
                "best_error": {r["group"]: r["best_error"] for r in v["cheapest"]
                               if r["level"] == 0.1}}
            for k, v in w["scenes"].items()}
    st = results.get("stability")
    if st:
        s["stability"] = {
            "yade_dt_safety": st["yade"]["thresholds"],
            "gamma_local_solve": st["gamma"]["thresholds"],
            "gamma_scene": [_pick(r, ("gamma", "local_iterations", "status", "not_converged_fraction",
                                      "sweeps_per_step", "error")) for r in st["gamma"]["rows"]],
            "cap": [_pick(r, ("max_iterations", "status", "not_converged_fraction", "err_l2", "error"))
                    for r in st["cap"]["rows"]],
            "dt": [_pick(r, ("dt_set", "status", "max_penetration_m", "err_l2", "error", "t_break_s"))
                   for r in st["dt"]["rows"]],
        }
    j = results.get("jam")
    if j:
        s["jam"] = j["summary"]
    kn = results.get("kernel")
    if kn:
        s["kernel"] = {"thread_speedup": kn.get("thread_speedup"),
                       "rows": [_pick(r, ("grains", "contacts", "variant", "ns_per_contact_sweep",
                                          "bytes_per_grain", "lanes")) for r in kn["rows"]]}
    sc = results.get("scaling")
    if sc:
        s["scaling"] = {"fits": sc["fits"],
                        "sizes": [_pick(r, ("grains", "contacts", "kernel_s_per_step",
                                            "kernel_ns_per_contact_sweep", "converged_s_per_step",
                                            "converged_sweeps_per_step", "peak_rss_mb",
                                            "yade_s_per_step", "yade_peak_rss_mb", "yade_status"))
                                  for r in sc["rows"]]}
    si = results.get("siconos")
    if si and "rows" in si:
        s["siconos"] = {"test_problems": si.get("test_problems"),
                        "ratios": si["ratios"],
                        "solved": [_pick(r, ("problem", "contacts", "solver", "tolerance", "reached",
                                             "seconds", "shared_residual", "own_error"))
                                   for r in si["rows"]]}
    elif si:
        s["siconos"] = si
    return s
