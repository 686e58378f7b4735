// The cmk page's strings (see catalogue.js).

export default {
};
