// The simula page's strings (see catalogue.js).

export default {
};
