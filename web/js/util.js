// Small DOM and formatting helpers shared by the views.

// el('div', {class: 'x', onclick: fn}, child, 'text', …)
export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs || {})) {
    if (value === undefined || value === null || value === false) continue;
    if (key.startsWith('on') && typeof value === 'function') {
      node.addEventListener(key.slice(2), value);
    } else if (key === 'class') {
      node.className = value;
    } else if (key === 'dataset') {
      Object.assign(node.dataset, value);
    } else if (value === true) {
      node.setAttribute(key, '');
    } else {
      node.setAttribute(key, String(value));
    }
  }
  for (const child of children.flat()) {
    if (child === undefined || child === null || child === false) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

export function num(value, digits = 3) {
  if (value === null || value === undefined || Number.isNaN(value)) return '—';
  if (typeof value !== 'number') return String(value);
  return value.toFixed(digits);
}

export function vec(values, digits = 2) {
  if (!Array.isArray(values)) return '—';
  return '(' + values.map((v) => num(v, digits)).join(', ') + ')';
}

export function mm(metres, digits = 1) {
  if (metres === null || metres === undefined) return '—';
  return (metres * 1000).toFixed(digits);
}

export function pct(rate) {
  if (rate === null || rate === undefined) return '—';
  return (rate * 100).toFixed(1) + ' %';
}

export function when(iso) {
  if (!iso) return '—';
  const d = new Date(iso);
  if (Number.isNaN(d.getTime())) return String(iso);
  return d.toLocaleString(undefined, { dateStyle: 'short', timeStyle: 'medium' });
}

export function score(pair) {
  return Array.isArray(pair) ? `${pair[0]}–${pair[1]}` : '—';
}

export function clear(node) {
  while (node.firstChild) node.removeChild(node.firstChild);
  return node;
}
