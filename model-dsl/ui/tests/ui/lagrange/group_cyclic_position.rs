// A group that lists the position of a cyclic coordinate (dropped from the states) is
// reported at that name.

model_dsl::model! {
    pub model Cart {
        params { m, c }
        coordinates { x }
        group motion { x, x_dot }
        kinetic 1/2 * m * der(x)^2;
        dissipation 1/2 * c * der(x)^2;
    }
}

fn main() {}
