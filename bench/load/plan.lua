-- wrk script: POST /api/plan with the paper's case-1 request (paper preset), keep-alive.
-- wrk itself reports "Non-2xx or 3xx responses" when any answer was an error.
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.body = [[{"ball": {"position": [-0.2, -0.4, 0.0], "velocity": [0.5, -5.0, 4.0], "spin": [10.0, 10.0, 10.0]},
 "target": [-0.3, 1.0],
 "objectives": [{"quantity": "landing_speed", "goal": "max", "weight": 0.5}],
 "planner": {"preset": "paper", "seed": 1}}]]

done = function(summary, latency, requests)
  io.write(string.format("errors: connect %d, read %d, write %d, status %d, timeout %d\n",
                         summary.errors.connect, summary.errors.read, summary.errors.write,
                         summary.errors.status, summary.errors.timeout))
  for _, p in ipairs({50, 90, 99, 99.9}) do
    io.write(string.format("p%g: %.3f ms\n", p, latency:percentile(p) / 1000.0))
  end
  io.write(string.format("requests/s: %.0f\n", summary.requests / (summary.duration / 1e6)))
end
