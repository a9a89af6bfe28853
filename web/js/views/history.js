// History: the matches, filtered and paged, and the statistics per strategy and opponent.
import { el, clear, when, score, mm, pct } from '../util.js';
import { get, problemBox, showProblem, csvUrl, csvLink } from '../api.js';
import { strategies, OPPONENTS } from '../catalog.js';
import { TableView } from '../tableview.js';
import { barChart } from '../charts.js';

export function createHistoryView(root) {
  const err = problemBox();
  const statsErr = problemBox();
  const form = el('form', { class: 'filters', id: 'history-filters', 'aria-label': 'Filters' });
  const body = el('tbody', { id: 'history-body' });
  const pager = el('div', { class: 'row pager' });
  const matchesCsv = csvLink('history-csv', 'Download matches (CSV)');
  const pageInfo = el('span', { class: 'muted', id: 'history-page' });
  const prevBtn = el('button', { type: 'button', class: 'secondary' }, '← Newer');
  const nextBtn = el('button', { type: 'button', class: 'secondary' }, 'Older →');
  pager.append(prevBtn, pageInfo, nextBtn);
  const statsStrategy = el('div', { id: 'stats-strategy' });
  const statsOpponent = el('div', { id: 'stats-opponent' });
  const statsKey = el('select', { id: 'stats-key' });
  const statsCanvas = el('canvas', { id: 'stats-heatmap', role: 'img', 'aria-label': 'Landing heat map of the statistics' });
  const statsChart = el('div', { class: 'chart', id: 'stats-rally-lengths' });

  const f = {
    strategy: el('select', { id: 'f-strategy', name: 'strategy' }, el('option', { value: '' }, 'any')),
    opponent: el('select', { id: 'f-opponent', name: 'opponent' }, el('option', { value: '' }, 'any'),
      ...OPPONENTS.map((o) => el('option', { value: o }, o))),
    result: el('select', { id: 'f-result', name: 'result' }, el('option', { value: '' }, 'any'),
      el('option', { value: 'won' }, 'won'), el('option', { value: 'lost' }, 'lost')),
    status: el('select', { id: 'f-status', name: 'status' }, el('option', { value: '' }, 'any'),
      ...['running', 'finished', 'stopped', 'aborted'].map((o) => el('option', { value: o }, o))),
    from: el('input', { id: 'f-from', name: 'from', type: 'date' }),
    to: el('input', { id: 'f-to', name: 'to', type: 'date' }),
    pageSize: el('select', { id: 'f-page-size', name: 'page_size' },
      ...['5', '10', '20', '50', '100'].map((n) => el('option', { value: n, selected: n === '20' }, n))),
  };
  const labels = { strategy: 'Strategy', opponent: 'Opponent', result: 'Result', status: 'Status',
    from: 'From', to: 'To', pageSize: 'Per page' };
  for (const [k, input] of Object.entries(f)) {
    form.append(el('div', { class: 'field' }, el('label', { for: input.id }, labels[k]), input));
  }
  form.append(el('div', { class: 'row' }, el('button', { type: 'submit' }, 'Apply filters'),
    el('button', { type: 'reset', class: 'secondary' }, 'Clear')));

  root.append(
    el('section', { class: 'card', 'aria-label': 'Matches' },
      el('h2', {}, 'Matches'), form, err,
      el('div', { class: 'scroll' },
        el('table', { class: 'data', id: 'history-table' },
          el('thead', {}, el('tr', {}, ...['Started', 'Status', 'Strategy', 'Opponent', 'Best of', 'Pace',
            'Games', 'Winner', 'Rallies', 'Returns', 'Mean error (mm)', ''].map((h) => el('th', { scope: 'col' }, h)))),
          body)),
      pager, el('div', { class: 'row' }, matchesCsv)),
    el('section', { class: 'card', 'aria-label': 'Statistics' },
      el('h2', {}, 'Statistics'), statsErr,
      el('div', { class: 'two-col' },
        el('div', {}, el('h3', {}, 'By strategy'), statsStrategy),
        el('div', {}, el('h3', {}, 'By opponent'), statsOpponent)),
      el('div', { class: 'field narrow' }, el('label', { for: 'stats-key' }, 'Heat map and rally lengths of'), statsKey),
      el('div', { class: 'two-col' },
        el('div', { class: 'canvas-host' }, statsCanvas),
        statsChart)));

  // page_token of each page shown so far: tokens[i] opens page i
  let tokens = [null];
  let page = 0;

  function query() {
    const q = { page_size: f.pageSize.value };
    for (const k of ['strategy', 'opponent', 'result', 'status']) if (f[k].value) q[k] = f[k].value;
    if (f.from.value) q.from = f.from.value;
    if (f.to.value) q.to = f.to.value + 'T23:59:59.999Z';  // the whole day (UTC)
    if (tokens[page]) q.page_token = tokens[page];
    return q;
  }

  let loads = 0;  // only the latest request's answer is shown
  async function loadPage() {
    showProblem(err, null);
    const mine = ++loads;
    try {
      matchesCsv.href = csvUrl('/api/matches', query());  // every match the filters keep
      const r = await get('/api/matches', query());
      if (mine !== loads) return;
      clear(body);
      for (const m of r.matches || []) {
        const games = Array.isArray(m.games) && m.games.length ? m.games.map(score).join(', ') : '—';
        const returns = m.robot_strikes ? `${m.robot_returns_on_table}/${m.robot_strikes}` : '—';
        const link = el('a', { href: `#/match/${encodeURIComponent(m.id)}` }, 'open');
        link.setAttribute('aria-label', `Open match ${m.id}`);
        body.append(el('tr', { dataset: { id: m.id } },
          el('td', {}, when(m.started_at)), el('td', {}, m.status), el('td', {}, m.strategy),
          el('td', {}, typeof m.opponent === 'string' ? m.opponent : 'custom'), el('td', {}, String(m.best_of)),
          el('td', {}, m.pace), el('td', {}, games), el('td', {}, m.winner || '—'),
          el('td', {}, String(m.rallies ?? '—')), el('td', {}, returns), el('td', {}, mm(m.mean_landing_error)),
          el('td', {}, link)));
      }
      if (!body.rows.length) body.append(el('tr', {}, el('td', { colspan: 12, class: 'muted' }, 'No matches.')));
      tokens = tokens.slice(0, page + 1);
      if (r.next_page_token) tokens.push(r.next_page_token);
      prevBtn.disabled = page === 0;
      nextBtn.disabled = !r.next_page_token;
      pageInfo.textContent = `page ${page + 1}`;
    } catch (e) {
      if (mine === loads) showProblem(err, e);
    }
  }

  function statsTable(rows) {
    if (!rows || !rows.length) return el('p', { class: 'muted' }, 'No matches yet.');
    return el('div', { class: 'scroll' }, el('table', { class: 'data' },
      el('thead', {}, el('tr', {}, ...['', 'Matches', 'Finished', 'Wins', 'Win rate', 'Strikes',
        'On table', 'Return rate', 'Mean error (mm)', 'Median (mm)'].map((h) => el('th', { scope: 'col' }, h)))),
      el('tbody', {}, ...rows.map((s) => el('tr', {},
        el('th', { scope: 'row' }, s.key), el('td', {}, String(s.matches)), el('td', {}, String(s.finished)),
        el('td', {}, String(s.wins)), el('td', {}, pct(s.win_rate)), el('td', {}, String(s.robot_strikes)),
        el('td', {}, String(s.returns_on_table)), el('td', {}, pct(s.return_rate)),
        el('td', {}, mm(s.mean_landing_error)), el('td', {}, mm(s.median_landing_error)))))));
  }

  const statsView = new TableView(statsCanvas, 'top');
  let statsRows = [];
  statsView.onResize = () => drawStats();
  function drawStats() {
    statsView.begin();
    const s = statsRows.find((x) => x.id === statsKey.value);
    if (!s) return;
    const hm = s.stats.landing_heatmap;
    if (hm && Array.isArray(hm.counts)) statsView.heat(hm.counts, { x: hm.x, y: hm.y });
  }
  function showStatsKey() {
    drawStats();
    const s = statsRows.find((x) => x.id === statsKey.value);
    const hist = (s && s.stats.rally_length_histogram) || [];
    if (!hist.length) {
      statsChart.replaceChildren(el('p', { class: 'muted' }, 'No rallies.'));
      return;
    }
    const max = Math.max(...hist.map((h) => h.strikes));
    const xs = [];
    const ys = [];
    for (let n = 0; n <= max; n++) {
      xs.push(n);
      const h = hist.find((x) => x.strikes === n);
      ys.push(h ? h.rallies : 0);
    }
    barChart(statsChart, { xs, ys, xLabel: 'robot strikes in the rally', yLabel: 'rallies', integerX: true });
  }
  statsKey.addEventListener('change', showStatsKey);

  async function loadStats() {
    showProblem(statsErr, null);
    try {
      const r = await get('/api/stats');
      statsStrategy.replaceChildren(statsTable(r.by_strategy));
      statsOpponent.replaceChildren(statsTable(r.by_opponent));
      const before = statsKey.value;
      statsRows = [
        ...(r.by_strategy || []).map((s) => ({ id: 'strategy:' + s.key, label: `strategy ${s.key}`, stats: s })),
        ...(r.by_opponent || []).map((s) => ({ id: 'opponent:' + s.key, label: `opponent ${s.key}`, stats: s })),
      ];
      statsKey.replaceChildren(...statsRows.map((x) => el('option', { value: x.id, selected: x.id === before }, x.label)));
      statsView.resize();
      showStatsKey();
    } catch (e) {
      showProblem(statsErr, e);
    }
  }

  form.addEventListener('submit', (ev) => { ev.preventDefault(); tokens = [null]; page = 0; loadPage(); });
  form.addEventListener('reset', () => setTimeout(() => { tokens = [null]; page = 0; loadPage(); }, 0));
  prevBtn.addEventListener('click', () => { if (page > 0) { page--; loadPage(); } });
  nextBtn.addEventListener('click', () => { if (tokens[page + 1]) { page++; loadPage(); } });

  let filled = false;
  return {
    async show() {
      if (!filled) {
        filled = true;
        try {
          for (const s of await strategies()) f.strategy.append(el('option', { value: s.name }, s.name));
        } catch (e) {
          showProblem(err, e);
        }
      }
      loadPage();
      loadStats();
    },
  };
}
