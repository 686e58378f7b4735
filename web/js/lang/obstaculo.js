// The obstaculo page's strings (see catalogue.js).

export default {
};
