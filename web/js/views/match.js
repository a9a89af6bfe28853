// One match: its summary, games, replay (replay_panel.js), rallies, a landing heat map, an error
// histogram and a rally-length chart.
import { el, clear, when, score, mm, num, vec } from '../util.js';
import { get, post, isCoach, problemBox, showProblem, csvUrl, csvLink } from '../api.js';
import { TableView, COLORS, binLandings } from '../tableview.js';
import { barChart, histogram } from '../charts.js';
import { anglesText, robotName } from '../racket.js';
import { createReplayPanel } from './replay_panel.js';

const MAX_RALLY_PAGES = 50;

export function createMatchView(root) {
  const err = problemBox();
  const title = el('h2', { id: 'match-title' }, 'Match');
  const summary = el('dl', { class: 'summary', id: 'match-summary' });
  const games = el('div', { id: 'match-games' });
  const stopBtn = el('button', { type: 'button', class: 'danger', hidden: true }, 'Stop match');
  const strikesCsv = csvLink('match-strikes-csv', 'Download strikes (CSV)');
  const heatCanvas = el('canvas', { id: 'match-heatmap', role: 'img', 'aria-label': 'Landing heat map' });
  const errorChart = el('div', { class: 'chart', id: 'error-histogram', 'aria-label': 'Error histogram' });
  const lengthChart = el('div', { class: 'chart', id: 'rally-length-chart', 'aria-label': 'Rally length chart' });
  const rallyBody = el('tbody', { id: 'rally-body' });
  const strikeHost = el('div', { id: 'rally-strikes' });
  const replay = createReplayPanel();

  root.append(
    el('section', { class: 'card' }, el('p', {}, el('a', { href: '#/history' }, '← History')),
      title, err, summary, games, el('div', { class: 'row' }, stopBtn, strikesCsv)),
    replay.element,
    el('div', { class: 'two-col' },
      el('section', { class: 'card', 'aria-label': 'Landing heat map' }, el('h3', {}, 'Where the robot\u2019s strikes landed'),
        el('div', { class: 'canvas-host' }, heatCanvas),
        el('p', { class: 'muted' }, 'Counts per cell of the opponent\u2019s half (6 × 4), dots: each landing.')),
      el('div', {},
        el('section', { class: 'card', 'aria-label': 'Error histogram' }, el('h3', {}, 'Landing error (mm)'), errorChart),
        el('section', { class: 'card', 'aria-label': 'Rally lengths' }, el('h3', {}, 'Rally length (robot strikes)'), lengthChart))),
    el('section', { class: 'card', 'aria-label': 'Rallies' }, el('h3', {}, 'Rallies'),
      el('div', { class: 'scroll' }, el('table', { class: 'data', id: 'rally-table' },
        el('thead', {}, el('tr', {}, ...['Rally', 'Game', 'Server', 'Winner', 'Reason', 'Score after',
          'Strategy', 'Robot strikes', 'On table', 'Mean error (mm)', ''].map((h) => el('th', { scope: 'col' }, h)))),
        rallyBody)),
      strikeHost));

  const heat = new TableView(heatCanvas, 'top');
  let landings = [];
  let matchId = null;
  heat.onResize = () => drawHeat();

  function drawHeat() {
    heat.begin();
    const counts = binLandings(landings);
    heat.heat(counts);
    for (const p of landings) heat.dot(p, COLORS.landing, 3);
    heatCanvas.dataset.landings = String(landings.length);
  }

  function renderSummary(m) {
    title.textContent = `Match ${m.id}`;
    const rows = [
      ['Status', m.status], ['Robot', robotName(m.robot) || 'paper (not recorded)'], ['Strategy', m.strategy], ['Parameters', m.params ? Object.entries(m.params).map(([k, v]) => `${k} = ${v}`).join(', ') : '—'],
      ['Opponent', typeof m.opponent === 'string' ? m.opponent : JSON.stringify(m.opponent)],
      ['Best of', m.best_of], ['Pace', m.pace], ['Preset', m.preset], ['Seed', m.seed],
      ['Started', when(m.started_at)], ['Finished', when(m.finished_at)], ['Winner', m.winner || '—'],
      ['Rallies', m.rallies], ['Robot strikes', m.robot_strikes], ['Returns on the table', m.robot_returns_on_table],
      ['Mean landing error', m.mean_landing_error === null ? '—' : `${mm(m.mean_landing_error)} mm`],
      ['Sensing', m.sensing === 'camera' && m.camera ? `camera ${m.camera.hz} Hz, σ ${mm(m.camera.sigma)} mm, latency ${mm(m.camera.latency)} ms` : (m.sensing || '—')],
      ['Points lost by the robot', m.robot_losses ? `${m.robot_losses.infeasible} infeasible, ${m.robot_losses.missed} missed, ${m.robot_losses.out} out, ${m.robot_losses.net} net` : '—'],
      ['Estimate error at the strike (median)', m.median_estimate_error ? `${mm(m.median_estimate_error.position)} mm, ${m.median_estimate_error.velocity.toFixed(3)} m/s, ${m.median_estimate_error.spin.toFixed(1)} rad/s` : '—'],
      ['Plans per strike (median)', m.median_plans ?? '—'],
      ['Event hash', m.event_hash || '—'],
    ];
    summary.dataset.robot = robotName(m.robot) || '';
    summary.dataset.sensing = m.sensing || '';
    summary.replaceChildren(...rows.flatMap(([k, v]) => [el('dt', {}, k), el('dd', {}, String(v ?? '—'))]));
    const detail = m.games_detail || (m.games || []).map((g, i) => ({ index: i, score: g }));
    games.replaceChildren(el('h3', {}, 'Games'),
      detail.length ? el('ul', { class: 'games-list' }, ...detail.map((g) => el('li', {}, `Game ${g.index + 1}: ${score(g.score)}`)))
        : el('p', { class: 'muted' }, 'No game finished.'));
    stopBtn.hidden = m.status !== 'running';
    stopBtn.disabled = !isCoach();
  }

  async function allRallies(id) {
    const out = [];
    let token = null;
    for (let i = 0; i < MAX_RALLY_PAGES; i++) {
      const r = await get(`/api/matches/${encodeURIComponent(id)}/rallies`, { page_size: 200, page_token: token });
      out.push(...(r.rallies || []));
      token = r.next_page_token;
      if (!token) break;
    }
    return out;
  }

  function showStrikes(rally) {
    strikeHost.replaceChildren(el('h4', {}, `Rally ${rally.index}: the robot's strikes`),
      el('div', { class: 'scroll' }, el('table', { class: 'data', id: 'strike-table' },
        el('thead', {}, el('tr', {}, ...['#', 'Serve', 'Feasible', 'T (s)', 'Racket v (m/s)', 'Racket ψ, θ', 'Target (m)',
          'Predicted landing (m)', 'World landing (m)', 'Error (mm)', 'Plan time (ms)', 'Result'].map((h) => el('th', { scope: 'col' }, h)))),
        el('tbody', {}, ...(rally.strikes || []).map((s) => el('tr', {},
          el('td', {}, String(s.index)), el('td', {}, s.serve ? 'yes' : ''), el('td', {}, s.feasible ? 'yes' : `no${s.reason ? ': ' + s.reason : ''}`),
          el('td', {}, num(s.time, 3)), el('td', {}, vec(s.racket_velocity)), el('td', { class: 'angles' }, anglesText(s.racket_angles)), el('td', {}, vec(s.target, 3)),
          el('td', {}, vec(s.predicted_landing, 3)), el('td', {}, vec(s.world_landing, 3)), el('td', {}, mm(s.error)),
          el('td', {}, num((s.plan_time ?? NaN) * 1000, 1)),
          el('td', {}, s.miss ? `missed${typeof s.miss === 'string' ? ' (' + s.miss + ')' : ''}` : s.on_opponent_half ? 'on table' : s.hit ? 'out' : 'no hit'))))))); 
  }

  // What a rally was played with (the strategy set mid-match is the rally's own, issue 18): its
  // parameters and the coach's objectives, for the strategy cell's tooltip.
  function playedWith(r) {
    const params = r.params && typeof r.params === 'object' ? Object.entries(r.params).map(([k, v]) => `${k} = ${v}`).join(', ') : '';
    const objectives = Array.isArray(r.objectives) && r.objectives.length
      ? r.objectives.map((o) => `${o.goal} ${o.quantity} × ${o.weight}`).join(', ') : 'none';
    return `parameters: ${params || '—'}; coach objectives: ${objectives}`;
  }

  function renderRallies(rallies) {
    clear(rallyBody);
    for (const r of rallies) {
      const strikes = r.strikes || [];
      const onTable = strikes.filter((s) => s.on_opponent_half).length;
      const errs = strikes.map((s) => s.error).filter((e) => typeof e === 'number');
      const mean = errs.length ? errs.reduce((a, b) => a + b, 0) / errs.length : null;
      const btn = el('button', { type: 'button', class: 'link', 'aria-label': `Strikes of rally ${r.index}` }, 'strikes');
      btn.addEventListener('click', () => showStrikes(r));
      rallyBody.append(el('tr', { dataset: { rally: r.index } },
        el('td', {}, String(r.index)), el('td', {}, String(r.game + 1)), el('td', {}, r.server), el('td', {}, r.winner),
        el('td', { class: 'wrap' }, r.reason + (r.detail ? ` (${r.detail})` : '')), el('td', {}, score(r.score)),
        el('td', { class: 'strategy', title: playedWith(r) }, r.strategy || '—'),
        el('td', {}, String(strikes.length)), el('td', {}, String(onTable)), el('td', {}, mm(mean)), el('td', {}, btn)));
    }
    if (!rallies.length) rallyBody.append(el('tr', {}, el('td', { colspan: 11, class: 'muted' }, 'No rallies recorded.')));
    rallyBody.parentElement.dataset.rallies = String(rallies.length);

    const strikes = rallies.flatMap((r) => r.strikes || []);
    landings = strikes.map((s) => s.world_landing).filter(Boolean);
    drawHeat();
    const errorsMm = strikes.map((s) => s.error).filter((e) => typeof e === 'number').map((e) => e * 1000);
    const h = histogram(errorsMm, 12);
    barChart(errorChart, { xs: h.xs, ys: h.ys, xLabel: 'error (mm)', yLabel: 'strikes', color: '#ff5a5f' });
    const maxLen = Math.max(0, ...rallies.map((r) => (r.strikes || []).length));
    const xs = [];
    const ys = [];
    for (let n = 0; n <= maxLen; n++) {
      xs.push(n);
      ys.push(rallies.filter((r) => (r.strikes || []).length === n).length);
    }
    barChart(lengthChart, { xs, ys, xLabel: 'robot strikes in the rally', yLabel: 'rallies', color: '#6ab0ff', integerX: true });
  }

  stopBtn.addEventListener('click', async () => {
    showProblem(err, null);
    try {
      renderSummary(await post(`/api/matches/${encodeURIComponent(matchId)}/stop`));
    } catch (e) {
      showProblem(err, e);
    }
  });

  return {
    hide() { replay.hide(); },
    async show(id) {
      matchId = id;
      showProblem(err, null);
      title.textContent = `Match ${id}`;
      strikesCsv.href = csvUrl(`/api/matches/${encodeURIComponent(id)}/strikes`);
      summary.replaceChildren();
      strikeHost.replaceChildren();
      root.dataset.loaded = 'false';
      heat.resize();
      try {
        const m = await get(`/api/matches/${encodeURIComponent(id)}`);
        if (matchId !== id) return;
        renderSummary(m);
        const rallies = await allRallies(id);
        if (matchId !== id) return;
        renderRallies(rallies);
        replay.show(m, rallies);
        root.dataset.loaded = 'true';
      } catch (e) {
        showProblem(err, e);
      }
    },
  };
}
